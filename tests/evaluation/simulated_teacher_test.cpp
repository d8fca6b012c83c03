// The simulated teacher driven by a scripted learner whose answers are fixed in advance, so that
// every question, introduction, end and metric can be worked out by hand (below, questions are
// numbered from 1; "k0, k1, ..." are the known categories in introduction order).
#include "oe3d/evaluation/simulated_teacher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "oe3d/core/error.h"

namespace oe3d::evaluation {
namespace {

// prefix + number (written so, GCC 12's -Wrestrict misfires on "literal" + std::string at -O3).
std::string Name(const char* prefix, std::size_t number) {
    std::string name(prefix);
    name += std::to_string(number);
    return name;
}

LabelledSet MakeSet(const std::vector<int>& views_per_category) {
    LabelledSet set;
    for (std::size_t c = 0; c < views_per_category.size(); ++c) {
        set.category_names.push_back(Name("c", c));
        for (int v = 0; v < views_per_category[c]; ++v) {
            set.category.push_back(static_cast<int>(c));
            set.instance.push_back(kNoInstance);
        }
    }
    return set;
}

// Answers question q (1-based) correctly when script[q - 1] is 'C'; otherwise wrongly, with
// "unknown" ('U') or another category ('W'). Records every call.
class ScriptedLearner : public Learner {
  public:
    ScriptedLearner(const LabelledSet& set, std::string script)
        : set_(set), script_(std::move(script)) {}

    void Teach(int category, std::span<const std::size_t> views) override {
        for (const auto v : views) {
            EXPECT_EQ(set_.category[v], category);
            EXPECT_TRUE(seen_.insert(v).second) << "view " << v << " shown twice";
        }
        taught.push_back(category);
    }
    int Ask(std::size_t view) override {
        EXPECT_TRUE(seen_.insert(view).second) << "view " << view << " shown twice";
        const char step = asked_ < script_.size() ? script_[asked_] : 'C';
        ++asked_;
        const int truth = set_.category[view];
        if (step == 'C') return truth;
        if (step == 'U') return ConfusionMatrix::kUnknownAnswer;
        return (truth + 1) % set_.NumCategories();
    }
    void Correct(std::size_t view, int true_category) override {
        EXPECT_EQ(set_.category[view], true_category);
        ++corrections;
    }

    std::vector<int> taught;
    int corrections = 0;

  private:
    const LabelledSet& set_;
    std::string script_;
    std::size_t asked_ = 0;
    std::set<std::size_t> seen_;
};

// The category asked by question q (1-based) of `run`.
int Asked(const LabelledSet& set, const TeacherRun& run, int q) {
    return set.category[run.questions[static_cast<std::size_t>(q - 1)]];
}

TEST(SimulatedTeacher, AllCorrectLearnsEveryCategoryInTheFewestQuestions) {
    // n = 1: Q1 correct, 1 >= n and 1.0 > tau: introduce k1 after 1 question.
    // n = 2: Q2 (k0), Q3 (k1): 2 >= n, accuracy 1: introduce k2 after 3 questions.
    // n = 3: Q4 (k0), Q5 (k1), Q6 (k2): accuracy 1, no category left: all learned.
    // QCI 6, ALC 3, AIC 3 (no corrections), GCA 1, APA mean(1, 1, 1) = 1.
    const auto set = MakeSet({10, 10, 10});
    ScriptedLearner learner(set, "");
    const auto run = RunSimulatedTeacher(set, learner, TeacherParams{}, 0);
    EXPECT_EQ(run.end, EndReason::kAllLearned);
    EXPECT_EQ(run.qci, 6);
    EXPECT_EQ(run.alc, 3);
    EXPECT_DOUBLE_EQ(run.aic, 3.0);
    EXPECT_DOUBLE_EQ(run.gca, 1.0);
    EXPECT_DOUBLE_EQ(run.apa, 1.0);
    ASSERT_EQ(run.introductions.size(), 3u);
    EXPECT_EQ(run.introductions[0].question, 0);
    EXPECT_EQ(run.introductions[1].question, 1);
    EXPECT_EQ(run.introductions[2].question, 3);
    const int k0 = run.introductions[0].category, k1 = run.introductions[1].category,
              k2 = run.introductions[2].category;
    EXPECT_EQ(std::set<int>({k0, k1, k2}), std::set<int>({0, 1, 2}));
    EXPECT_EQ(learner.taught, std::vector<int>({k0, k1, k2}));
    const std::vector<int> expected = {k0, k0, k1, k0, k1, k2};
    for (int q = 1; q <= 6; ++q) EXPECT_EQ(Asked(set, run, q), expected[q - 1]) << "Q" << q;
}

TEST(SimulatedTeacher, SlidingWindowOfThreeNDecidesTheIntroduction) {
    // tau = 0.67.
    // n = 1: Q1 C -> 1/1 > tau: introduce k1 (after 1 question).
    // n = 2 (window 6): Q2 k0 W 0/1; Q3 k1 C 1/2; Q4 k0 C 2/3 = 0.667 (not > 0.67);
    //   Q5 k1 C 3/4 = 0.75 > tau with 4 >= 2: introduce k2 (after 5 questions).
    // n = 3 (window 9): Q6 k0 W, Q7 k1 U, Q8 k2 W, Q9 k0 U -> 0/4; then correct:
    //   Q10 k1 1/5, Q11 k2 2/6, Q12 k0 3/7, Q13 k1 4/8, Q14 k2 5/9;
    //   Q15 k0: the window is now Q7..Q15 = 6/9 = 0.667, not > tau;
    //   Q16 k1: Q8..Q16 = 7/9 = 0.778 > tau (all 11 answers since Q5 would give 7/11 = 0.636):
    //   no category left: all learned.
    // QCI 16; wrong Q2, Q6, Q7, Q8, Q9: 5 corrections; GCA 11/16; ALC 3;
    // AIC (3 * 3 + 5) / 3 = 14/3; APA mean(1, 3/4, 7/9).
    const auto set = MakeSet({20, 20, 20});
    ScriptedLearner learner(set, "CWCCCWUWUCCCCCCC");
    const auto run = RunSimulatedTeacher(set, learner, TeacherParams{}, 3);
    EXPECT_EQ(run.end, EndReason::kAllLearned);
    EXPECT_EQ(run.qci, 16);
    EXPECT_EQ(run.alc, 3);
    EXPECT_EQ(learner.corrections, 5);
    EXPECT_DOUBLE_EQ(run.gca, 11.0 / 16.0);
    EXPECT_DOUBLE_EQ(run.aic, 14.0 / 3.0);
    ASSERT_EQ(run.tau_accuracies.size(), 3u);
    EXPECT_DOUBLE_EQ(run.tau_accuracies[0], 1.0);
    EXPECT_DOUBLE_EQ(run.tau_accuracies[1], 0.75);
    EXPECT_DOUBLE_EQ(run.tau_accuracies[2], 7.0 / 9.0);
    EXPECT_DOUBLE_EQ(run.apa, (1.0 + 0.75 + 7.0 / 9.0) / 3.0);
    ASSERT_EQ(run.introductions.size(), 3u);
    EXPECT_EQ(run.introductions[1].question, 1);
    EXPECT_EQ(run.introductions[2].question, 5);
    const int k0 = run.introductions[0].category, k1 = run.introductions[1].category,
              k2 = run.introductions[2].category;
    const std::vector<int> expected = {k0, k0, k1, k0, k1, k0, k1, k2,
                                       k0, k1, k2, k0, k1, k2, k0, k1};
    for (int q = 1; q <= 16; ++q) EXPECT_EQ(Asked(set, run, q), expected[q - 1]) << "Q" << q;
    const std::vector<double> accuracy = {1,   0,       0.5,     2.0 / 3, 0.75,    0,
                                          0,   0,       0,       0.2,     2.0 / 6, 3.0 / 7,
                                          0.5, 5.0 / 9, 6.0 / 9, 7.0 / 9};
    const std::vector<int> known = {1, 2, 2, 2, 2, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3};
    ASSERT_EQ(run.curve.size(), 16u);
    for (std::size_t q = 0; q < 16; ++q) {
        EXPECT_DOUBLE_EQ(run.curve[q].accuracy, accuracy[q]) << "Q" << q + 1;
        EXPECT_EQ(run.curve[q].known, known[q]) << "Q" << q + 1;
    }
    EXPECT_EQ(run.stored[static_cast<std::size_t>(k0)], 3 + 3);  // Q2, Q6, Q9
    EXPECT_EQ(run.stored[static_cast<std::size_t>(k1)], 3 + 1);  // Q7
    EXPECT_EQ(run.stored[static_cast<std::size_t>(k2)], 3 + 1);  // Q8
}

TEST(SimulatedTeacher, BreakPointAfterTheWindowPlusOneHundredQuestions) {
    // Always wrong: n = 1 never exceeds tau, so the run breaks after 3 * 1 + 100 = 103
    // questions. QCI 103, ALC 1, AIC (3 + 103) / 1, GCA 0, APA = the last accuracy = 0.
    const auto set = MakeSet({110, 110});
    ScriptedLearner learner(set, std::string(200, 'W'));
    const auto run = RunSimulatedTeacher(set, learner, TeacherParams{}, 0);
    EXPECT_EQ(run.end, EndReason::kBreakPoint);
    EXPECT_EQ(run.qci, 103);
    EXPECT_EQ(run.alc, 1);
    EXPECT_DOUBLE_EQ(run.aic, 106.0);
    EXPECT_DOUBLE_EQ(run.gca, 0.0);
    EXPECT_DOUBLE_EQ(run.apa, 0.0);
    EXPECT_TRUE(run.tau_accuracies.empty());
}

TEST(SimulatedTeacher, BreakPointAfterALearnedCategoryAveragesTheLastAccuracyIn) {
    // Q1 C: introduce k1 (APA gets 1). n = 2: window 6, break after 6 + 100 = 106 questions
    // since the introduction. Answers alternate W, C, W, C ...: the accuracy is 0, 1/2, 1/3,
    // 2/4, 2/5, 3/6 and then always 3/6, never above tau. QCI 1 + 106 = 107, ALC 2,
    // corrections 53, AIC (6 + 53) / 2, GCA (1 + 53) / 107, APA mean(1, 0.5).
    const auto set = MakeSet({200, 200, 200});
    std::string script = "C";
    for (int i = 0; i < 106; ++i) script += (i % 2 == 0) ? 'W' : 'C';
    ScriptedLearner learner(set, script);
    const auto run = RunSimulatedTeacher(set, learner, TeacherParams{}, 1);
    EXPECT_EQ(run.end, EndReason::kBreakPoint);
    EXPECT_EQ(run.qci, 107);
    EXPECT_EQ(run.alc, 2);
    EXPECT_EQ(learner.corrections, 53);
    EXPECT_DOUBLE_EQ(run.aic, (6.0 + 53.0) / 2.0);
    EXPECT_DOUBLE_EQ(run.gca, 54.0 / 107.0);
    EXPECT_DOUBLE_EQ(run.apa, 0.75);
}

TEST(SimulatedTeacher, EndsWhenAKnownCategoryRunsOutOfViews) {
    // One category of 5 views, always unknown: 3 are taught, Q1 and Q2 use the other two, then
    // the category to ask has no unseen view. QCI 2, AIC 5, APA = last accuracy 0.
    const auto set = MakeSet({5});
    ScriptedLearner learner(set, "UUUU");
    const auto run = RunSimulatedTeacher(set, learner, TeacherParams{}, 0);
    EXPECT_EQ(run.end, EndReason::kViewsExhausted);
    EXPECT_EQ(run.qci, 2);
    EXPECT_EQ(run.alc, 1);
    EXPECT_DOUBLE_EQ(run.aic, 5.0);
    EXPECT_DOUBLE_EQ(run.apa, 0.0);
}

TEST(SimulatedTeacher, ACategoryWithTooFewViewsToIntroduceEndsTheRun) {
    // Two categories, one with only 2 views (fewer than the 3 an introduction teaches).
    // Whichever comes first, the run ends when it is to be introduced.
    const auto set = MakeSet({2, 50});
    ScriptedLearner learner(set, "");
    const auto run = RunSimulatedTeacher(set, learner, TeacherParams{}, 0);
    EXPECT_EQ(run.end, EndReason::kViewsExhausted);
    EXPECT_LE(run.alc, 1);
    for (const auto& intro : run.introductions) EXPECT_EQ(intro.category, 1);
}

TEST(SimulatedTeacher, SameSeedAndRunGiveTheSameQuestionsAndOthersDiffer) {
    const auto set = MakeSet({30, 30, 30, 30});
    auto play = [&](std::uint64_t seed, int run_index) {
        ScriptedLearner learner(set, "CWCWWCCCWC");
        TeacherParams params;
        params.seed = seed;
        return RunSimulatedTeacher(set, learner, params, run_index);
    };
    const auto a = play(7, 2), b = play(7, 2), c = play(7, 3), d = play(8, 2);
    EXPECT_EQ(a.questions, b.questions);
    EXPECT_NE(a.questions, c.questions);
    EXPECT_NE(a.questions, d.questions);
}

TEST(SimulatedTeacher, SummaryIsMeanAndSampleStd) {
    std::vector<TeacherRun> runs(2);
    runs[0].qci = 10;
    runs[1].qci = 20;
    runs[0].gca = 0.5;
    runs[1].gca = 0.7;
    const auto summary = Summarize(runs);
    EXPECT_DOUBLE_EQ(summary.qci.mean, 15.0);
    EXPECT_NEAR(summary.qci.std, std::sqrt(50.0), 1e-12);
    EXPECT_NEAR(summary.gca.mean, 0.6, 1e-12);
}

TEST(SimulatedTeacher, RejectsBadParams) {
    const auto set = MakeSet({10});
    ScriptedLearner learner(set, "");
    TeacherParams params;
    params.tau = 1.5;
    EXPECT_THROW(RunSimulatedTeacher(set, learner, params, 0), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::evaluation
