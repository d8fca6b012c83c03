#include "oe3d/evaluation/simulated_teacher.h"

#include <deque>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"

namespace oe3d::evaluation {

void TeacherParams::Validate() const {
    if (!(tau >= 0.0 && tau < 1.0)) {
        throw InvalidArgument("tau must be in [0, 1), got " + std::to_string(tau));
    }
    if (intro_views < 1) throw InvalidArgument("intro_views must be at least 1");
    if (window_factor < 1) throw InvalidArgument("window_factor must be at least 1");
    if (break_questions < 1) throw InvalidArgument("break_questions must be at least 1");
}

std::string_view EndReasonName(EndReason reason) {
    switch (reason) {
        case EndReason::kAllLearned:
            return "all-learned";
        case EndReason::kBreakPoint:
            return "break-point";
        case EndReason::kViewsExhausted:
            return "views-exhausted";
    }
    return "?";
}

namespace {

// The unseen views of one category, in their shuffled order.
struct Deck {
    std::vector<std::size_t> views;
    std::size_t next = 0;
    std::size_t left() const { return views.size() - next; }
    std::size_t Draw() { return views[next++]; }
};

}  // namespace

TeacherRun RunSimulatedTeacher(const LabelledSet& set, Learner& learner,
                               const TeacherParams& params, int run) {
    params.Validate();
    set.Validate("simulated teacher");
    const int categories = set.NumCategories();

    // 1. The run's shuffles: the category order first, then each category's views.
    Rng rng = Rng(params.seed).Fork(static_cast<std::uint64_t>(run));
    std::vector<Deck> decks(static_cast<std::size_t>(categories));
    for (std::size_t v = 0; v < set.size(); ++v) {
        decks[static_cast<std::size_t>(set.category[v])].views.push_back(v);
    }
    std::vector<int> order;
    for (int c = 0; c < categories; ++c) {
        if (!decks[static_cast<std::size_t>(c)].views.empty()) order.push_back(c);
    }
    rng.Shuffle(std::span<int>(order));
    for (auto& deck : decks) rng.Shuffle(std::span<std::size_t>(deck.views));

    TeacherRun result;
    result.run = run;
    result.stored.assign(static_cast<std::size_t>(categories), 0);
    std::vector<int> known;  // in introduction order
    int correct_total = 0;
    std::deque<bool> since_intro;  // answers since the last introduction (the window's source)
    int asked_since_intro = 0;
    double accuracy = 0.0;

    auto introduce = [&](int category) {
        auto& deck = decks[static_cast<std::size_t>(category)];
        if (deck.left() < static_cast<std::size_t>(params.intro_views)) return false;
        std::vector<std::size_t> views;
        for (int i = 0; i < params.intro_views; ++i) views.push_back(deck.Draw());
        learner.Teach(category, views);
        known.push_back(category);
        result.stored[static_cast<std::size_t>(category)] += params.intro_views;
        result.introductions.push_back({result.qci, category});
        since_intro.clear();
        asked_since_intro = 0;
        return true;
    };

    std::size_t next_category = 0;
    result.end = EndReason::kAllLearned;
    bool ended = order.empty();
    if (!ended) {
        if (!introduce(order[next_category++])) {
            result.end = EndReason::kViewsExhausted;
            ended = true;
        }
    }
    while (!ended) {
        const int n = static_cast<int>(known.size());
        const int category = known[static_cast<std::size_t>(asked_since_intro % n)];
        auto& deck = decks[static_cast<std::size_t>(category)];
        if (deck.left() == 0) {
            result.end = EndReason::kViewsExhausted;
            break;
        }
        const std::size_t view = deck.Draw();
        const int answer = learner.Ask(view);
        const bool correct = answer == category;
        if (!correct) {
            learner.Correct(view, category);
            ++result.stored[static_cast<std::size_t>(category)];
        }
        ++result.qci;
        ++asked_since_intro;
        correct_total += correct ? 1 : 0;
        result.questions.push_back(view);
        result.answers.push_back(answer);

        // 4. Protocol accuracy over the answers since the last introduction, at most 3n.
        const auto window = static_cast<std::size_t>(params.window_factor * n);
        since_intro.push_back(correct);
        if (since_intro.size() > window) since_intro.pop_front();
        int window_correct = 0;
        for (const bool c : since_intro) window_correct += c ? 1 : 0;
        accuracy = static_cast<double>(window_correct) / static_cast<double>(since_intro.size());
        result.curve.push_back({accuracy, n, correct});

        // 5. and 6.
        if (asked_since_intro >= n && accuracy > params.tau) {
            result.tau_accuracies.push_back(accuracy);
            if (next_category == order.size()) {
                result.end = EndReason::kAllLearned;
                break;
            }
            if (!introduce(order[next_category++])) {
                result.end = EndReason::kViewsExhausted;
                break;
            }
            continue;
        }
        if (asked_since_intro >= static_cast<int>(window) + params.break_questions) {
            result.end = EndReason::kBreakPoint;
            break;
        }
    }

    // Metrics.
    std::vector<double> apa_values = result.tau_accuracies;
    if (result.end != EndReason::kAllLearned && asked_since_intro > 0) {
        apa_values.push_back(accuracy);
    }
    result.alc = static_cast<int>(known.size());
    int stored_total = 0;
    for (const int c : known) stored_total += result.stored[static_cast<std::size_t>(c)];
    result.aic = known.empty() ? 0.0 : static_cast<double>(stored_total) / result.alc;
    result.gca = result.qci == 0 ? 0.0 : static_cast<double>(correct_total) / result.qci;
    result.apa = Summarize(apa_values).mean;
    return result;
}

TeacherSummary Summarize(std::span<const TeacherRun> runs) {
    std::vector<double> qci, alc, aic, gca, apa;
    for (const auto& run : runs) {
        qci.push_back(run.qci);
        alc.push_back(run.alc);
        aic.push_back(run.aic);
        gca.push_back(run.gca);
        apa.push_back(run.apa);
    }
    return {Summarize(qci), Summarize(alc), Summarize(aic), Summarize(gca), Summarize(apa)};
}

}  // namespace oe3d::evaluation
