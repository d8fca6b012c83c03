#include "oe3d/evaluation/cross_validation.h"

#include <algorithm>
#include <chrono>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/core/random.h"
#include "oe3d/representation/method.h"

namespace oe3d::evaluation {

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void CrossValParams::Validate() const {
    if (folds < 2) throw InvalidArgument("--folds: need at least 2, got " + std::to_string(folds));
    if (!(pool_fraction > 0.0 && pool_fraction <= 1.0)) {
        throw InvalidArgument("--pool-fraction must be in (0, 1], got " +
                              std::to_string(pool_fraction));
    }
    if (parallel_folds < 0) {
        throw InvalidArgument("--parallel-folds must be at least 0, got " +
                              std::to_string(parallel_folds));
    }
    if (pool_max_rows < 1) {
        throw InvalidArgument("--pool-max-rows must be at least 1, got " +
                              std::to_string(pool_max_rows));
    }
}

CrossValResult CrossValidate(const LabelledSet& set,
                             std::span<const features::ViewFeatures> features,
                             const learning::AgentParams& params, const CrossValParams& cv) {
    return CrossValidate(set, MemoryFeatureSource(features), params, cv);
}

CrossValResult CrossValidate(const LabelledSet& set, const FeatureSource& features,
                             const learning::AgentParams& params, const CrossValParams& cv) {
    const auto start = std::chrono::steady_clock::now();
    cv.Validate();
    params.Validate();
    if (features.size() != set.size()) {
        throw InvalidArgument("cross-validation: " + std::to_string(features.size()) +
                              " feature sets for " + std::to_string(set.size()) + " views");
    }
    const auto folds = MakeFolds(set, cv.folds, cv.split, cv.seed);

    CrossValResult result;
    result.params = params;
    result.cv = cv;
    result.categories = set.category_names;
    result.fold_of_view.assign(set.size(), -1);
    for (std::size_t f = 0; f < folds.size(); ++f) {
        for (const auto v : folds[f]) result.fold_of_view[v] = static_cast<int>(f);
    }
    result.folds.resize(folds.size());

    learning::AgentParams fold_params = params;
    fold_params.method.threads = 1;  // the folds are the parallel axis
    fold_params.features.threads = 1;
    const bool needs_pool = representation::NeedsPool(params.method.method);
    const Rng root(cv.seed);
    ProgressCounter progress(cv.progress, "fold", folds.size());

    const int threads = ResolveThreads(cv.threads);
    const int at_once = cv.parallel_folds > 0 ? std::min(cv.parallel_folds, threads) : threads;
    const int fold_threads = std::max(1, threads / at_once);
    ParallelForDynamic(folds.size(), at_once, [&](std::size_t f) {
        const auto fold_start = std::chrono::steady_clock::now();
        const auto& test = folds[f];
        const auto train = Complement(set.size(), test);
        FoldResult& out = result.folds[f];
        out.fold = static_cast<int>(f);
        out.train_views = train.size();
        out.test_views = test.size();
        out.pool_seed = root.Fork(kPoolStream + f).Next();
        FeatureMatrix pool;
        if (needs_pool) {
            const auto pool_views =
                SamplePool(train, cv.pool_fraction, out.pool_seed, cv.pool_max_rows,
                           [&](std::size_t v) { return features.SpinImageRows(v); });
            out.pool_views = pool_views.size();
            pool = StackSpinImages(features, pool_views);
            out.pool_rows = static_cast<std::size_t>(pool.rows());
        }
        learning::Agent agent(fold_params, pool);
        agent.SetThreads(fold_threads);
        pool = FeatureMatrix();  // the method keeps what it learned from it, not the pool
        // One category's training views at a time (their Teach holds them; the agent keeps a
        // copy of each).
        std::vector<std::vector<std::size_t>> per_category(
            static_cast<std::size_t>(set.NumCategories()));
        for (const auto v : train)
            per_category[static_cast<std::size_t>(set.category[v])].push_back(v);
        for (int c = 0; c < set.NumCategories(); ++c) {
            const auto& indices = per_category[static_cast<std::size_t>(c)];
            if (indices.empty()) continue;
            std::vector<features::ViewFeatures> views;
            views.reserve(indices.size());
            for (const auto v : indices) views.push_back(features.Get(v));
            agent.Teach(set.category_names[static_cast<std::size_t>(c)], views);
        }
        agent.UpdateTopics();
        out.confusion = ConfusionMatrix(set.NumCategories());
        for (const auto v : test) {
            const auto answer = agent.Recognize(features.Get(v));
            int index = ConfusionMatrix::kUnknownAnswer;
            for (int c = 0; c < set.NumCategories(); ++c) {
                if (set.category_names[static_cast<std::size_t>(c)] == answer.category) index = c;
            }
            out.confusion.Add(set.category[v], index);
        }
        out.accuracy = out.confusion.Accuracy();
        out.seconds = SecondsSince(fold_start);
        progress.Finished(f, out.accuracy);
    });

    result.confusion = ConfusionMatrix(set.NumCategories());
    std::vector<double> accuracies;
    for (const auto& fold : result.folds) {
        result.confusion.Merge(fold.confusion);
        accuracies.push_back(fold.accuracy);
    }
    result.accuracy = Summarize(accuracies);
    result.seconds = SecondsSince(start);
    return result;
}

}  // namespace oe3d::evaluation
