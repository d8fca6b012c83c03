// The simulated teacher of the open-ended protocol (Chauhan and Seabra Lopes 2011, as used by
// Kasaei et al. 2018 and Kasaei 2019, section V-C), following the authors' reference code with
// the deviations written down in docs/evaluation.md ("Simulated teacher").
//
// One run:
//   1. Rng(seed).Fork(run) shuffles the category order, then each category's views (categories
//      in index order); a view is never shown twice.
//   2. Introducing a category teaches its next `intro_views` unseen views.
//   3. Questions cycle round-robin over the known categories in introduction order, restarting
//      at the first after each introduction; each question shows the category's next unseen
//      view. A wrong answer (unknown included) is corrected: the view becomes an instance of
//      its true category.
//   4. Protocol accuracy, after each answer: over all answers since the last introduction while
//      there are fewer than 3n, else over the last 3n (n = known categories).
//   5. When at least n questions were asked since the last introduction and the accuracy
//      exceeds tau, the next category is introduced (or, when none is left, the run ends:
//      kAllLearned).
//   6. Otherwise the run ends at the break-point (kBreakPoint) when 3n + break_questions
//      questions were asked since the last introduction, or when the category to be asked (or
//      introduced) has no unseen view left (kViewsExhausted).
//
// Metrics: QCI = questions (teaching views not counted); ALC = known categories at the end
// (the last introduced included); AIC = stored instances (teaching views + corrections) per
// known category; GCA = correct answers / questions; APA = mean of the protocol accuracies
// recorded each time tau was exceeded, plus the accuracy at the end when the run ended
// otherwise (break-point or views exhausted) after at least one question since the last
// introduction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "oe3d/evaluation/labelled_set.h"
#include "oe3d/evaluation/metrics.h"

namespace oe3d::evaluation {

// What the teacher talks to. Categories and views are indices into the LabelledSet.
// Threading: one learner per run; never shared between runs.
class Learner {
  public:
    virtual ~Learner() = default;
    // Teaches `views` as instances of `category` (a new category the first time).
    virtual void Teach(int category, std::span<const std::size_t> views) = 0;
    // The learner's answer for `view`: a category index, or ConfusionMatrix::kUnknownAnswer.
    virtual int Ask(std::size_t view) = 0;
    // The teacher's correction after a wrong answer.
    virtual void Correct(std::size_t view, int true_category) = 0;
};

struct TeacherParams {
    double tau = 0.67;          // protocol threshold: accuracy at least twice the error rate
    int intro_views = 3;        // views taught when a category is introduced
    int window_factor = 3;      // the accuracy window is window_factor * n answers
    int break_questions = 100;  // break-point: this many questions after the window
    std::uint64_t seed = 1;

    void Validate() const;  // InvalidArgument naming the field
};

enum class EndReason { kAllLearned, kBreakPoint, kViewsExhausted };
std::string_view EndReasonName(EndReason reason);

struct CurvePoint {
    double accuracy = 0.0;  // protocol accuracy after this answer
    int known = 0;          // known categories when the question was asked
    bool correct = false;
};

struct Introduction {
    int question = 0;  // questions asked before it (0 for the first category)
    int category = 0;
};

struct TeacherRun {
    int run = 0;
    int qci = 0;
    int alc = 0;
    double aic = 0.0;
    double gca = 0.0;
    double apa = 0.0;
    EndReason end = EndReason::kAllLearned;
    std::vector<CurvePoint> curve;            // one per question
    std::vector<Introduction> introductions;  // in order
    std::vector<double> tau_accuracies;       // the accuracies APA averages, in order
    std::vector<std::size_t> questions;       // the view of each question, in order
    std::vector<int> answers;                 // the learner's answer to each
    std::vector<int> stored;                  // per category index: stored instances (0 = unknown)
};

// Plays run number `run` with `learner` on `set`. Categories without views are skipped.
TeacherRun RunSimulatedTeacher(const LabelledSet& set, Learner& learner,
                               const TeacherParams& params, int run);

struct TeacherSummary {
    MeanStd qci, alc, aic, gca, apa;
};
TeacherSummary Summarize(std::span<const TeacherRun> runs);

}  // namespace oe3d::evaluation
