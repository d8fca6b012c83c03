#include "oe3d/evaluation/open_ended.h"

#include <chrono>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/core/random.h"
#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/evaluation/splits.h"
#include "oe3d/representation/method.h"

namespace oe3d::evaluation {

void OpenEndedParams::Validate() const {
    if (runs < 1) throw InvalidArgument("--runs: need at least 1, got " + std::to_string(runs));
    if (first_run < 0 || first_run > 1000000 - runs) {
        throw InvalidArgument("--first-run must be in 0..1000000 - runs, got " +
                              std::to_string(first_run));
    }
    if (!(pool_fraction > 0.0 && pool_fraction <= 1.0)) {
        throw InvalidArgument("--pool-fraction must be in (0, 1], got " +
                              std::to_string(pool_fraction));
    }
    if (pool_max_rows < 1) {
        throw InvalidArgument("--pool-max-rows must be at least 1, got " +
                              std::to_string(pool_max_rows));
    }
    teacher.Validate();
}

AgentLearner::AgentLearner(learning::Agent agent, const LabelledSet& set,
                           const FeatureSource& features)
    : agent_(std::move(agent)), set_(set), features_(features) {}

void AgentLearner::Teach(int category, std::span<const std::size_t> views) {
    std::vector<features::ViewFeatures> taught;
    taught.reserve(views.size());
    for (const auto v : views) taught.push_back(features_.Get(v));
    agent_.Teach(set_.category_names[static_cast<std::size_t>(category)], taught);
}

int AgentLearner::Ask(std::size_t view) {
    const auto answer = agent_.Recognize(features_.Get(view));
    for (int c = 0; c < set_.NumCategories(); ++c) {
        if (set_.category_names[static_cast<std::size_t>(c)] == answer.category) return c;
    }
    return ConfusionMatrix::kUnknownAnswer;
}

void AgentLearner::Correct(std::size_t view, int true_category) {
    agent_.Correct(features_.Get(view),
                   set_.category_names[static_cast<std::size_t>(true_category)]);
}

OpenEndedResult RunOpenEnded(const LabelledSet& set,
                             std::span<const features::ViewFeatures> features,
                             const learning::AgentParams& params, const OpenEndedParams& protocol) {
    return RunOpenEnded(set, MemoryFeatureSource(features), params, protocol);
}

OpenEndedResult RunOpenEnded(const LabelledSet& set, const FeatureSource& features,
                             const learning::AgentParams& params, const OpenEndedParams& protocol) {
    const auto start = std::chrono::steady_clock::now();
    protocol.Validate();
    params.Validate();
    set.Validate("open-ended");
    if (features.size() != set.size()) {
        throw InvalidArgument("open-ended: " + std::to_string(features.size()) +
                              " feature sets for " + std::to_string(set.size()) + " views");
    }
    OpenEndedResult result;
    result.params = params;
    result.protocol = protocol;
    result.categories = set.category_names;

    FeatureMatrix pool;
    if (representation::NeedsPool(params.method.method)) {
        std::vector<std::size_t> all(set.size());
        for (std::size_t v = 0; v < all.size(); ++v) all[v] = v;
        const auto pool_seed = Rng(protocol.teacher.seed).Fork(kOpenEndedPoolStream).Next();
        const auto pool_views =
            SamplePool(all, protocol.pool_fraction, pool_seed, protocol.pool_max_rows,
                       [&](std::size_t v) { return features.SpinImageRows(v); });
        result.pool_views = pool_views.size();
        pool = StackSpinImages(features, pool_views);
        result.pool_rows = static_cast<std::size_t>(pool.rows());
    }
    learning::AgentParams run_params = params;
    run_params.method.threads = 1;  // the runs are the parallel axis
    run_params.features.threads = 1;

    result.runs.resize(static_cast<std::size_t>(protocol.runs));
    result.run_seconds.resize(result.runs.size());
    ProgressCounter progress(protocol.progress, "run", result.runs.size());
    ParallelForDynamic(result.runs.size(), protocol.threads, [&](std::size_t r) {
        const auto run_start = std::chrono::steady_clock::now();
        AgentLearner learner(learning::Agent(run_params, pool), set, features);
        result.runs[r] = RunSimulatedTeacher(set, learner, protocol.teacher,
                                             protocol.first_run + static_cast<int>(r));
        result.run_seconds[r] =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
        progress.Finished(r, result.runs[r].gca);
    });
    result.summary = Summarize(result.runs);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

}  // namespace oe3d::evaluation
