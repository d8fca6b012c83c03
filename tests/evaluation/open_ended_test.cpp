// evaluation::RunOpenEnded on a synthetic set (synthetic_set.h): the runs, their summary,
// the pool, determinism whatever the threads, progress reports and errors.
#include "oe3d/evaluation/open_ended.h"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <set>
#include <vector>

#include "oe3d/core/error.h"
#include "synthetic_set.h"
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

using testing::MakeSyntheticSet;
using testing::SmallParams;

OpenEndedParams Runs(int runs, int threads = 2, std::uint64_t seed = 1) {
    OpenEndedParams protocol;
    protocol.runs = runs;
    protocol.threads = threads;
    protocol.teacher.seed = seed;
    protocol.teacher.break_questions = 40;
    return protocol;
}

TEST(RunOpenEnded, LearnsEverySeparableCategoryInEveryRun) {
    const auto data = MakeSyntheticSet(4, 2, 6);  // 48 views
    const auto result = RunOpenEnded(data.set, data.features, SmallParams("bow"), Runs(3));
    ASSERT_EQ(result.runs.size(), 3u);
    ASSERT_EQ(result.run_seconds.size(), 3u);
    EXPECT_EQ(result.pool_views, static_cast<std::size_t>(std::lround(0.75 * 48)));
    for (std::size_t r = 0; r < result.runs.size(); ++r) {
        EXPECT_EQ(result.runs[r].run, static_cast<int>(r));
        EXPECT_EQ(result.runs[r].alc, 4);
        EXPECT_EQ(result.runs[r].end, EndReason::kAllLearned);
        EXPECT_EQ(result.runs[r].curve.size(), static_cast<std::size_t>(result.runs[r].qci));
    }
    const auto summary = Summarize(result.runs);
    EXPECT_EQ(result.summary.qci.mean, summary.qci.mean);
    EXPECT_EQ(result.summary.gca.mean, summary.gca.mean);
    EXPECT_EQ(result.summary.alc.mean, 4.0);
    EXPECT_EQ(result.categories, data.set.category_names);
    // Runs differ from each other (each its own seeded order).
    EXPECT_NE(result.runs[0].questions, result.runs[1].questions);
}

TEST(RunOpenEnded, SameSeedSameRunsWhateverTheThreads) {
    const auto data = MakeSyntheticSet(3, 2, 6);
    const auto params = SmallParams("hybrid");
    const auto a = RunOpenEnded(data.set, data.features, params, Runs(3, 1));
    const auto b = RunOpenEnded(data.set, data.features, params, Runs(3, 2));
    ASSERT_EQ(a.runs.size(), b.runs.size());
    for (std::size_t r = 0; r < a.runs.size(); ++r) {
        EXPECT_EQ(a.runs[r].questions, b.runs[r].questions);
        EXPECT_EQ(a.runs[r].answers, b.runs[r].answers);
        EXPECT_EQ(a.runs[r].gca, b.runs[r].gca);
    }
    const auto other = RunOpenEnded(data.set, data.features, params, Runs(3, 2, 2));
    EXPECT_NE(other.runs[0].questions, a.runs[0].questions);
}

TEST(RunOpenEnded, AShardMakesTheSameRunsAsTheWholeSet) {
    const auto data = MakeSyntheticSet(3, 2, 6);
    const auto params = SmallParams("bow");
    const auto whole = RunOpenEnded(data.set, data.features, params, Runs(4));
    auto shard_protocol = Runs(2);
    shard_protocol.first_run = 2;
    const auto shard = RunOpenEnded(data.set, data.features, params, shard_protocol);
    ASSERT_EQ(shard.runs.size(), 2u);
    for (std::size_t r = 0; r < 2; ++r) {
        const auto& expected = whole.runs[r + 2];
        EXPECT_EQ(shard.runs[r].run, expected.run);
        EXPECT_EQ(shard.runs[r].questions, expected.questions);
        EXPECT_EQ(shard.runs[r].answers, expected.answers);
        EXPECT_EQ(shard.runs[r].gca, expected.gca);
    }
    EXPECT_NE(shard.runs[0].questions, whole.runs[0].questions);
    auto bad = Runs(2);
    bad.first_run = -1;
    EXPECT_THROW(bad.Validate(), InvalidArgument);
}

TEST(RunOpenEnded, ReportsProgressOncePerRun) {
    const auto data = MakeSyntheticSet(3, 2, 5);
    auto protocol = Runs(4);
    std::vector<ProgressStep> steps;
    std::mutex mutex;
    protocol.progress = [&](const ProgressStep& step) {
        std::lock_guard lock(mutex);
        steps.push_back(step);
    };
    const auto result = RunOpenEnded(data.set, data.features, SmallParams("race"), protocol);
    EXPECT_EQ(result.pool_views, 0u);  // race has no dictionary
    ASSERT_EQ(steps.size(), 4u);
    std::set<std::size_t> runs;
    for (std::size_t i = 0; i < steps.size(); ++i) {
        EXPECT_EQ(steps[i].unit, "run");
        EXPECT_EQ(steps[i].done, i + 1);
        EXPECT_EQ(steps[i].total, 4u);
        EXPECT_DOUBLE_EQ(steps[i].score, result.runs[steps[i].index].gca);
        runs.insert(steps[i].index);
    }
    EXPECT_EQ(runs.size(), 4u);
}

TEST(RunOpenEnded, FromTheFeatureCacheTheSameRunsAsFromMemory) {
    const auto data = MakeSyntheticSet(3, 2, 6);
    const oe3d::testing::TempDir dir;
    const auto cached = testing::CachedSource(data, dir.path());
    for (const std::string method : {"bow", "hybrid", "race"}) {
        const auto params = SmallParams(method);
        const auto held = RunOpenEnded(data.set, data.features, params, Runs(3));
        const auto read = RunOpenEnded(data.set, *cached, params, Runs(3));
        EXPECT_EQ(read.pool_views, held.pool_views) << method;
        EXPECT_EQ(read.pool_rows, held.pool_rows) << method;
        ASSERT_EQ(read.runs.size(), held.runs.size());
        for (std::size_t r = 0; r < held.runs.size(); ++r) {
            EXPECT_EQ(read.runs[r].questions, held.runs[r].questions) << method;
            EXPECT_EQ(read.runs[r].answers, held.runs[r].answers) << method;
            EXPECT_EQ(read.runs[r].gca, held.runs[r].gca) << method;
        }
    }
}

// A run reads the views it teaches, asks and corrects with, and the pool's once: never the set.
TEST(RunOpenEnded, ReadsOnlyThePoolAndTheViewsItShows) {
    const auto data = MakeSyntheticSet(4, 2, 12);  // 96 views
    const MemoryFeatureSource memory(data.features);
    const testing::CountingSource source(memory);
    auto protocol = Runs(2, 1);
    const auto result = RunOpenEnded(data.set, source, SmallParams("bow"), protocol);
    int shown = static_cast<int>(result.pool_views);
    for (const auto& run : result.runs) {
        int wrong = 0;
        for (std::size_t q = 0; q < run.questions.size(); ++q) {
            wrong += run.answers[q] != data.set.category[run.questions[q]] ? 1 : 0;
        }
        shown += protocol.teacher.intro_views * static_cast<int>(run.introductions.size()) +
                 run.qci + wrong;  // a corrected view is read again to be taught
    }
    EXPECT_EQ(source.reads(), shown);
    EXPECT_LT(source.reads() - static_cast<int>(result.pool_views), 2 * 96);
}

TEST(RunOpenEnded, ThePoolCapKeepsAPrefixOfTheSeededSample) {
    const auto data = MakeSyntheticSet(4, 2, 6);  // 48 views of 24 spin images
    const auto params = SmallParams("bow");
    const auto uncapped = RunOpenEnded(data.set, data.features, params, Runs(2));
    EXPECT_EQ(uncapped.pool_views, 36u);
    EXPECT_EQ(uncapped.pool_rows, 36u * 24);
    auto protocol = Runs(2);
    protocol.pool_max_rows = 36 * 24;  // exactly the pool: it does not bind
    const auto at_cap = RunOpenEnded(data.set, data.features, params, protocol);
    EXPECT_EQ(at_cap.pool_views, 36u);
    EXPECT_EQ(at_cap.runs[0].answers, uncapped.runs[0].answers);
    protocol.pool_max_rows = 100;
    const auto capped = RunOpenEnded(data.set, data.features, params, protocol);
    EXPECT_EQ(capped.pool_views, 4u);
    EXPECT_EQ(capped.pool_rows, 96u);
    protocol.pool_max_rows = 0;
    EXPECT_THROW(RunOpenEnded(data.set, data.features, params, protocol), InvalidArgument);
}

TEST(RunOpenEnded, RejectsBadParametersAndMismatchedFeatures) {
    const auto data = MakeSyntheticSet(3, 2, 4);
    EXPECT_THROW(RunOpenEnded(data.set, data.features, SmallParams("bow"), Runs(0)),
                 InvalidArgument);
    auto protocol = Runs(2);
    protocol.pool_fraction = 1.5;
    EXPECT_THROW(RunOpenEnded(data.set, data.features, SmallParams("bow"), protocol),
                 InvalidArgument);
    const std::span<const features::ViewFeatures> fewer(data.features.data(), 3);
    EXPECT_THROW(RunOpenEnded(data.set, fewer, SmallParams("bow"), Runs(2)), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::evaluation
