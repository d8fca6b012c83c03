// evaluation::CrossValidate on a synthetic set (synthetic_set.h): folds, pools, determinism,
// thread independence, progress reports and its errors.
#include "oe3d/evaluation/cross_validation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <set>
#include <stdexcept>
#include <vector>

#include "oe3d/core/error.h"
#include "synthetic_set.h"
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

using testing::MakeSyntheticSet;
using testing::SmallParams;

CrossValParams Folds(int folds, SplitKind split = SplitKind::kView, std::uint64_t seed = 1) {
    CrossValParams cv;
    cv.folds = folds;
    cv.split = split;
    cv.seed = seed;
    cv.threads = 2;
    return cv;
}

TEST(CrossValidate, EveryViewIsHeldOutOnceAndEveryFoldIsAccountedFor) {
    const auto data = MakeSyntheticSet(4, 2, 5);  // 40 views
    const auto result =
        CrossValidate(data.set, data.features, SmallParams("bow"), Folds(5, SplitKind::kView));
    ASSERT_EQ(result.folds.size(), 5u);
    ASSERT_EQ(result.fold_of_view.size(), data.set.size());
    std::vector<std::size_t> held_out(5, 0);
    for (const int f : result.fold_of_view) {
        ASSERT_GE(f, 0);
        ASSERT_LT(f, 5);
        ++held_out[static_cast<std::size_t>(f)];
    }
    std::size_t tested = 0;
    for (const auto& fold : result.folds) {
        EXPECT_EQ(fold.test_views, held_out[static_cast<std::size_t>(fold.fold)]);
        EXPECT_EQ(fold.train_views + fold.test_views, data.set.size());
        // Stratified: 10 views per category over 5 folds = 2 of each category per fold.
        EXPECT_EQ(fold.test_views, 8u);
        // The pool: a seeded 75% of the training views.
        EXPECT_EQ(fold.pool_views, static_cast<std::size_t>(std::lround(0.75 * 32)));
        EXPECT_EQ(fold.confusion.Total(), static_cast<std::int64_t>(fold.test_views));
        tested += fold.test_views;
    }
    EXPECT_EQ(tested, data.set.size());
    EXPECT_EQ(result.confusion.Total(), static_cast<std::int64_t>(data.set.size()));
    EXPECT_EQ(result.categories, data.set.category_names);
    // Distinct pool seeds per fold.
    std::set<std::uint64_t> seeds;
    for (const auto& fold : result.folds) seeds.insert(fold.pool_seed);
    EXPECT_EQ(seeds.size(), 5u);
}

TEST(CrossValidate, LearnsSeparableCategoriesAndSummarisesTheFolds) {
    const auto data = MakeSyntheticSet(4, 2, 5);
    for (const char* method : {"bow", "race", "hybrid"}) {
        SCOPED_TRACE(method);
        const auto result = CrossValidate(data.set, data.features, SmallParams(method), Folds(5));
        EXPECT_GE(result.accuracy.mean, 0.9);
        double sum = 0.0;
        for (const auto& fold : result.folds) {
            EXPECT_DOUBLE_EQ(fold.accuracy, fold.confusion.Accuracy());
            sum += fold.accuracy;
        }
        EXPECT_NEAR(result.accuracy.mean, sum / 5.0, 1e-12);
        EXPECT_EQ(result.params.method.method, method);
        if (std::string(method) == "race") {
            for (const auto& fold : result.folds) EXPECT_EQ(fold.pool_views, 0u);  // no pool
        }
    }
}

TEST(CrossValidate, LabelsShuffledAcrossCategoriesScoreNearChance) {
    auto data = MakeSyntheticSet(4, 2, 5);
    // Deal the category labels round robin over the views: a label says nothing about a view.
    for (std::size_t v = 0; v < data.set.size(); ++v)
        data.set.category[v] = static_cast<int>(v % 4);
    data.set.instance_names.clear();
    std::fill(data.set.instance.begin(), data.set.instance.end(), kNoInstance);
    const auto result = CrossValidate(data.set, data.features, SmallParams("bow"), Folds(5));
    EXPECT_LT(result.accuracy.mean, 0.55);
}

TEST(CrossValidate, SameSeedSameResultWhateverTheThreadsOtherSeedOtherFolds) {
    const auto data = MakeSyntheticSet(3, 2, 6);
    auto one = Folds(4);
    one.threads = 1;
    auto two = Folds(4);
    two.threads = 2;
    const auto params = SmallParams("hybrid");
    const auto a = CrossValidate(data.set, data.features, params, one);
    const auto b = CrossValidate(data.set, data.features, params, two);
    EXPECT_EQ(a.fold_of_view, b.fold_of_view);
    ASSERT_EQ(a.folds.size(), b.folds.size());
    for (std::size_t f = 0; f < a.folds.size(); ++f) {
        EXPECT_EQ(a.folds[f].accuracy, b.folds[f].accuracy);
        EXPECT_EQ(a.folds[f].pool_seed, b.folds[f].pool_seed);
        for (int t = 0; t < 3; ++t) {
            for (int c = 0; c <= 3; ++c) {
                EXPECT_EQ(a.folds[f].confusion.count(t, c), b.folds[f].confusion.count(t, c));
            }
        }
    }
    // One fold at a time, its agent recognising on both threads: the same answers.
    auto one_at_a_time = two;
    one_at_a_time.parallel_folds = 1;
    const auto c = CrossValidate(data.set, data.features, params, one_at_a_time);
    for (std::size_t f = 0; f < a.folds.size(); ++f) {
        for (int t = 0; t < 3; ++t) {
            for (int k = 0; k <= 3; ++k) {
                EXPECT_EQ(a.folds[f].confusion.count(t, k), c.folds[f].confusion.count(t, k));
            }
        }
    }
    one_at_a_time.parallel_folds = -1;
    EXPECT_THROW(CrossValidate(data.set, data.features, params, one_at_a_time), InvalidArgument);
    const auto other =
        CrossValidate(data.set, data.features, params, Folds(4, SplitKind::kView, 2));
    EXPECT_NE(other.fold_of_view, a.fold_of_view);
}

TEST(CrossValidate, InstanceSplitHoldsOutWholeObjects) {
    const auto data = MakeSyntheticSet(3, 3, 4);
    const auto result =
        CrossValidate(data.set, data.features, SmallParams("bow"), Folds(3, SplitKind::kInstance));
    // Every view of one physical object is in the same fold.
    std::vector<int> fold_of_instance(data.set.instance_names.size(), -1);
    for (std::size_t v = 0; v < data.set.size(); ++v) {
        auto& f = fold_of_instance[static_cast<std::size_t>(data.set.instance[v])];
        if (f < 0) f = result.fold_of_view[v];
        EXPECT_EQ(f, result.fold_of_view[v]) << "view " << v;
    }
    EXPECT_EQ(result.cv.split, SplitKind::kInstance);
}

TEST(CrossValidate, ReportsProgressOncePerFold) {
    const auto data = MakeSyntheticSet(3, 2, 5);
    auto cv = Folds(5);
    std::vector<ProgressStep> steps;
    std::mutex mutex;
    cv.progress = [&](const ProgressStep& step) {
        std::lock_guard lock(mutex);
        steps.push_back(step);
    };
    const auto result = CrossValidate(data.set, data.features, SmallParams("bow"), cv);
    ASSERT_EQ(steps.size(), 5u);
    std::set<std::size_t> folds;
    for (std::size_t i = 0; i < steps.size(); ++i) {
        EXPECT_EQ(steps[i].unit, "fold");
        EXPECT_EQ(steps[i].done, i + 1);
        EXPECT_EQ(steps[i].total, 5u);
        EXPECT_GE(steps[i].elapsed_seconds, 0.0);
        EXPECT_DOUBLE_EQ(steps[i].score, result.folds[steps[i].index].accuracy);
        folds.insert(steps[i].index);
    }
    EXPECT_EQ(folds.size(), 5u);
    EXPECT_EQ(steps.back().remaining_seconds, 0.0);
    // A callback that throws does not stop the evaluation.
    cv.progress = [](const ProgressStep&) { throw std::runtime_error("log full"); };
    EXPECT_EQ(CrossValidate(data.set, data.features, SmallParams("bow"), cv).accuracy.mean,
              result.accuracy.mean);
}

TEST(CrossValidate, FromTheFeatureCacheTheSameFoldsAsFromMemory) {
    const auto data = MakeSyntheticSet(4, 2, 5);
    const oe3d::testing::TempDir dir;
    const auto cached = testing::CachedSource(data, dir.path());
    for (const std::string method : {"bow", "hybrid", "race"}) {
        const auto held = CrossValidate(data.set, data.features, SmallParams(method), Folds(5));
        const auto read = CrossValidate(data.set, *cached, SmallParams(method), Folds(5));
        ASSERT_EQ(read.folds.size(), held.folds.size());
        for (std::size_t f = 0; f < held.folds.size(); ++f) {
            EXPECT_EQ(read.folds[f].accuracy, held.folds[f].accuracy) << method;
            EXPECT_EQ(read.folds[f].pool_rows, held.folds[f].pool_rows) << method;
        }
        const int n = held.confusion.categories();
        for (int truth = 0; truth < n; ++truth) {
            for (int answer = 0; answer <= n; ++answer) {
                EXPECT_EQ(read.confusion.count(truth, answer), held.confusion.count(truth, answer));
            }
        }
    }
}

// A fold reads each view once to teach or test it, and its pool's once.
TEST(CrossValidate, ReadsEachViewOncePerFoldAndThePool) {
    const auto data = MakeSyntheticSet(4, 2, 5);
    const MemoryFeatureSource memory(data.features);
    const testing::CountingSource source(memory);
    const auto result = CrossValidate(data.set, source, SmallParams("bow"), Folds(5));
    int expected = 0;
    for (const auto& fold : result.folds) {
        expected += static_cast<int>(fold.train_views + fold.test_views + fold.pool_views);
    }
    EXPECT_EQ(source.reads(), expected);
}

TEST(CrossValidate, ThePoolCapBoundsEveryFoldsPool) {
    const auto data = MakeSyntheticSet(4, 2, 5);  // 24 spin images a view
    auto cv = Folds(5);
    const auto uncapped = CrossValidate(data.set, data.features, SmallParams("bow"), cv);
    for (const auto& fold : uncapped.folds) EXPECT_EQ(fold.pool_rows, fold.pool_views * 24);
    cv.pool_max_rows = 200;
    const auto capped = CrossValidate(data.set, data.features, SmallParams("bow"), cv);
    for (const auto& fold : capped.folds) {
        EXPECT_EQ(fold.pool_views, 8u);  // 8 x 24 = 192 <= 200
        EXPECT_EQ(fold.pool_rows, 192u);
    }
    cv.pool_max_rows = -5;
    EXPECT_THROW(CrossValidate(data.set, data.features, SmallParams("bow"), cv), InvalidArgument);
}

TEST(CrossValidate, RejectsBadParametersAndMismatchedFeatures) {
    const auto data = MakeSyntheticSet(3, 2, 4);
    EXPECT_THROW(CrossValidate(data.set, data.features, SmallParams("bow"), Folds(1)),
                 InvalidArgument);
    auto cv = Folds(3);
    cv.pool_fraction = 0.0;
    EXPECT_THROW(CrossValidate(data.set, data.features, SmallParams("bow"), cv), InvalidArgument);
    EXPECT_THROW(CrossValidate(data.set, data.features, SmallParams("no-such-method"), Folds(3)),
                 InvalidArgument);
    const std::span<const features::ViewFeatures> fewer(data.features.data(),
                                                        data.features.size() - 1);
    EXPECT_THROW(CrossValidate(data.set, fewer, SmallParams("bow"), Folds(3)), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::evaluation
