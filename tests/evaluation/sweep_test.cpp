#include "oe3d/evaluation/sweep.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"
#include "oe3d/dictionary/kmeans.h"
#include "oe3d/evaluation/json_files.h"
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

using nlohmann::json;

constexpr const char* kGrid = R"({
  "fixed": {"method": "hybrid", "folds": 10, "seed": 1},
  "grid": {"voxel_size": [0.02, 0.04], "topics": [70, 80, 90], "specific_words": [50, 70]}
})";

// A fake evaluation whose score is a known function of the configuration:
// 0.8 - voxel_size + topics / 1000 + specific_words / 10000.
double Score(const json& config) {
    return 0.8 - config["voxel_size"].get<double>() + config["topics"].get<double>() / 1000.0 +
           config["specific_words"].get<double>() / 10000.0;
}

TEST(Sweep, GridIsTheCartesianProductInFileOrder) {
    const auto grid = ParseGrid(kGrid, "grid.json");
    ASSERT_EQ(grid.size(), 12u);
    ASSERT_EQ(grid.axes.size(), 3u);
    EXPECT_EQ(grid.axes[0].first, "voxel_size");  // file order, not alphabetical
    // The last parameter varies fastest.
    EXPECT_EQ(GridConfig(grid, 0)["specific_words"], 50);
    EXPECT_EQ(GridConfig(grid, 1)["specific_words"], 70);
    EXPECT_EQ(GridConfig(grid, 2)["topics"], 80);
    EXPECT_EQ(GridConfig(grid, 11)["voxel_size"], 0.04);
    EXPECT_EQ(GridConfig(grid, 11)["method"], "hybrid");
    std::set<std::string> hashes;
    for (std::size_t k = 0; k < grid.size(); ++k) hashes.insert(ConfigHash(GridConfig(grid, k)));
    EXPECT_EQ(hashes.size(), 12u);
}

TEST(Sweep, PaperTableOneGridHasNineHundredConfigurations) {
    const auto source = std::getenv("OE3D_SOURCE_DIR");
    if (!source) GTEST_SKIP() << "OE3D_SOURCE_DIR not set";
    std::ifstream in(std::filesystem::path(source) / "experiments/grids/paper_table1.json");
    ASSERT_TRUE(in.good());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto grid = ParseGrid(text, "paper_table1.json");
    EXPECT_EQ(grid.size(), 900u);
}

TEST(Sweep, BadGridsAreFormatErrors) {
    EXPECT_THROW(ParseGrid("{", "g"), FormatError);
    EXPECT_THROW(ParseGrid(R"({"grid": {"k": []}})", "g"), FormatError);
    EXPECT_THROW(ParseGrid(R"({"grid": {"k": [1]}, "fixed": {"k": 2}})", "g"), FormatError);
    EXPECT_THROW(ParseGrid(R"({"grid": {"k": [[1]]}})", "g"), FormatError);
    EXPECT_THROW(ParseGrid(R"({"grid": {"k": [1]}, "extra": 1})", "g"), FormatError);
}

TEST(Sweep, RemembersKMeansResultsBitForBitWhileItRuns) {
    // Configurations that differ only in topics share their k-means (here k = specific_words
    // / 10 over one matrix): the second of each pair is the remembered result, equal bit for
    // bit to a fresh computation; after the sweep the memo is off again.
    Rng rng(5);
    FeatureMatrix data(400, 12);
    for (Eigen::Index i = 0; i < data.rows(); ++i) {
        for (Eigen::Index j = 0; j < data.cols(); ++j) {
            data(i, j) = static_cast<float>(rng.Uniform()) + static_cast<float>(i % 7);
        }
    }
    auto params_of = [](const json& config) {
        dictionary::KMeansParams params;
        params.clusters = config["specific_words"].get<int>() / 10;
        params.seed = 3;
        return params;
    };
    const auto grid = ParseGrid(R"({"fixed": {"method": "hybrid"},
        "grid": {"topics": [70, 80], "specific_words": [50, 70]}})",
                                "grid.json");
    ASSERT_EQ(dictionary::GetKMeansMemoStats().capacity, 0u);
    std::map<std::string, dictionary::KMeansResult> fresh;
    for (std::size_t k = 0; k < grid.size(); ++k) {
        const auto config = GridConfig(grid, k);
        fresh[config.dump()] = dictionary::KMeans(data, params_of(config));
    }
    const auto before = dictionary::GetKMeansMemoStats();
    EXPECT_EQ(before.entries, 0u);
    std::mutex mutex;
    std::map<std::string, dictionary::KMeansResult> swept;
    oe3d::testing::TempDir dir;
    RunSweep(grid, dir.path(), Shard{}, 1, [&](const json& config) {
        EXPECT_GT(dictionary::GetKMeansMemoStats().capacity, 0u);
        auto result = dictionary::KMeans(data, params_of(config));
        std::lock_guard lock(mutex);
        swept[config.dump()] = std::move(result);
        return json{{"accuracy", {{"mean", 0.5}}}};
    });
    const auto after = dictionary::GetKMeansMemoStats();
    EXPECT_EQ(after.hits - before.hits, 2u);  // the second configuration of each k
    EXPECT_EQ(after.misses - before.misses, 2u);
    EXPECT_EQ(after.capacity, 0u);
    EXPECT_EQ(after.entries, 0u);  // forgotten with the sweep
    ASSERT_EQ(swept.size(), fresh.size());
    for (const auto& [config, expected] : fresh) {
        const auto& got = swept.at(config);
        ASSERT_EQ(got.centres.rows(), expected.centres.rows()) << config;
        EXPECT_EQ(std::memcmp(got.centres.data(), expected.centres.data(),
                              sizeof(float) * static_cast<std::size_t>(expected.centres.size())),
                  0)
            << config;
        EXPECT_EQ(got.assignment, expected.assignment) << config;
        EXPECT_EQ(got.iterations, expected.iterations) << config;
        EXPECT_EQ(std::memcmp(&got.objective, &expected.objective, sizeof(double)), 0) << config;
    }
    // The memo keys on every input that decides the result: another seed is another entry.
    {
        const dictionary::KMeansMemoScope memo(1 << 20);
        auto params = params_of(GridConfig(grid, 0));
        dictionary::KMeans(data, params);
        params.threads = 2;  // threads do not change the result: a hit
        dictionary::KMeans(data, params);
        params.seed = 4;
        const auto other = dictionary::KMeans(data, params);
        const auto stats = dictionary::GetKMeansMemoStats();
        EXPECT_EQ(stats.entries, 2u);
        EXPECT_EQ(stats.hits - after.hits, 1u);
        dictionary::SetKMeansMemo(0);
        const auto again = dictionary::KMeans(data, params);
        EXPECT_EQ(other.assignment, again.assignment);
    }
}

TEST(Sweep, ShardsPartitionTheGrid) {
    EXPECT_THROW(ParseShard("3/3"), InvalidArgument);
    EXPECT_THROW(ParseShard("1"), InvalidArgument);
    EXPECT_THROW(ParseShard("a/2"), InvalidArgument);
    EXPECT_THROW(ParseShard("1/2x"), InvalidArgument);
    const auto grid = ParseGrid(kGrid, "grid.json");
    oe3d::testing::TempDir dir;
    std::atomic<int> calls{0};
    auto evaluate = [&](const json& config) {
        ++calls;
        return json{{"accuracy", {{"mean", Score(config)}}}};
    };
    std::size_t total = 0;
    for (int i = 0; i < 5; ++i) {
        const auto stats =
            RunSweep(grid, dir.path(), ParseShard(std::to_string(i) + "/5"), 2, evaluate);
        EXPECT_EQ(stats.skipped, 0u);  // shards never overlap
        total += stats.evaluated;
    }
    EXPECT_EQ(total, 12u);
    EXPECT_EQ(calls, 12);
}

TEST(Sweep, ResumesSkippingFinishedAndRedoingCorruptConfigurations) {
    const auto grid = ParseGrid(kGrid, "grid.json");
    oe3d::testing::TempDir dir;
    std::atomic<int> calls{0};
    auto evaluate = [&](const json& config) {
        ++calls;
        return json{{"accuracy", {{"mean", Score(config)}}}};
    };
    // A first attempt that stopped after the first half of the grid (shard 0/2 = 6 of 12).
    EXPECT_EQ(RunSweep(grid, dir.path(), ParseShard("0/2"), 1, evaluate).evaluated, 6u);
    const auto stats = RunSweep(grid, dir.path(), Shard{}, 2, evaluate);
    EXPECT_EQ(stats.skipped, 6u);
    EXPECT_EQ(stats.evaluated, 6u);
    EXPECT_EQ(calls, 12);
    // Everything finished: nothing to do.
    EXPECT_EQ(RunSweep(grid, dir.path(), Shard{}, 2, evaluate).evaluated, 0u);
    // A corrupt entry is evaluated again.
    const auto file = dir / (ConfigHash(GridConfig(grid, 3)) + ".json");
    std::ofstream(file) << "{\"config\": ";
    calls = 0;
    EXPECT_EQ(RunSweep(grid, dir.path(), Shard{}, 2, evaluate).evaluated, 1u);
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(ReadJson(file)["index"], 3);
}

TEST(Sweep, AFailedConfigurationIsRecordedTheOthersGoOnAndResumingRetriesIt) {
    const auto grid = ParseGrid(kGrid, "grid.json");
    oe3d::testing::TempDir dir;
    std::atomic<bool> fail{true};
    std::atomic<int> calls{0};
    // K = 90 fails deterministically (grid indices 4, 5, 10, 11), once as an oe3d error and
    // once as another std::exception; every other configuration succeeds.
    auto evaluate = [&](const json& config) {
        ++calls;
        if (fail && config["topics"] == 90) {
            if (config["voxel_size"] == 0.02) throw InvalidInput("view 7: no points");
            throw std::runtime_error("out of memory");
        }
        return json{{"accuracy", {{"mean", Score(config)}}}};
    };
    std::vector<std::pair<std::size_t, std::string>> lines;
    std::mutex lines_mutex;
    auto progress = [&](const ProgressStep& step) {
        std::lock_guard lock(lines_mutex);
        lines.emplace_back(step.index, std::string(step.error));
    };
    for (const int jobs : {1, 2}) {
        oe3d::testing::TempDir run;
        calls = 0;
        lines.clear();
        const auto stats = RunSweep(grid, run.path(), Shard{}, jobs, evaluate, progress);
        EXPECT_EQ(calls, 12) << "jobs " << jobs;  // the shard did not stop at the first error
        EXPECT_EQ(stats.in_shard, 12u);
        EXPECT_EQ(stats.evaluated, 8u);
        EXPECT_EQ(stats.failed, 4u);
        ASSERT_EQ(stats.failures.size(), 4u);
        const std::size_t expected[] = {4, 5, 10, 11};
        for (std::size_t i = 0; i < 4; ++i) {
            EXPECT_EQ(stats.failures[i].index, expected[i]);
            EXPECT_EQ(stats.failures[i].hash, ConfigHash(GridConfig(grid, expected[i])));
        }
        EXPECT_EQ(stats.failures[0].error, "view 7: no points");
        EXPECT_EQ(stats.failures[3].error, "out of memory");
        ASSERT_EQ(lines.size(), 12u);  // one progress line per configuration, failed ones too
        std::size_t error_lines = 0;
        for (const auto& [index, error] : lines) {
            if (!error.empty()) {
                ++error_lines;
                EXPECT_EQ(GridConfig(grid, index)["topics"], 90);
            }
        }
        EXPECT_EQ(error_lines, 4u);
    }
    // The record of each failure, and no finished file for it.
    const auto stats = RunSweep(grid, dir.path(), Shard{}, 2, evaluate);
    ASSERT_EQ(stats.failed, 4u);
    for (const auto& failure : stats.failures) {
        EXPECT_FALSE(std::filesystem::exists(dir / (failure.hash + ".json")));
        const auto record = ReadJson(dir / (failure.hash + ".failed.json"));
        EXPECT_EQ(record["config"], GridConfig(grid, failure.index));
        EXPECT_EQ(record["index"], failure.index);
        EXPECT_EQ(record["error"], failure.error);
    }
    // The summary counts the finished ones and lists the failed ones.
    auto summary = SummarizeSweep(dir.path(), "/accuracy/mean");
    EXPECT_EQ(summary.configs, 8u);
    ASSERT_EQ(summary.failures.size(), 4u);
    for (const auto& failure : summary.failures) {
        EXPECT_EQ(failure.config["topics"], 90);
        EXPECT_FALSE(failure.error.empty());
    }
    // Resuming retries exactly the failed ones; their records go once they succeed.
    fail = false;
    calls = 0;
    const auto resumed = RunSweep(grid, dir.path(), Shard{}, 2, evaluate);
    EXPECT_EQ(calls, 4);
    EXPECT_EQ(resumed.skipped, 8u);
    EXPECT_EQ(resumed.evaluated, 4u);
    EXPECT_EQ(resumed.failed, 0u);
    for (const auto& failure : stats.failures) {
        EXPECT_TRUE(std::filesystem::exists(dir / (failure.hash + ".json")));
        EXPECT_FALSE(std::filesystem::exists(dir / (failure.hash + ".failed.json")));
    }
    summary = SummarizeSweep(dir.path(), "/accuracy/mean");
    EXPECT_EQ(summary.configs, 12u);
    EXPECT_TRUE(summary.failures.empty());
    // A stale failure record beside a finished file (another shard's host) is not a failure;
    // a folder where everything failed is InvalidInput naming the failures.
    WriteJson(dir / (stats.failures[0].hash + ".failed.json"), json{{"error", "stale"}});
    EXPECT_TRUE(SummarizeSweep(dir.path(), "/accuracy/mean").failures.empty());
    oe3d::testing::TempDir all_failed;
    RunSweep(grid, all_failed.path(), Shard{}, 2,
             [](const json&) -> json { throw IoError("disk full"); });
    try {
        SummarizeSweep(all_failed.path(), "/accuracy/mean");
        ADD_FAILURE() << "no InvalidInput";
    } catch (const InvalidInput& error) {
        EXPECT_NE(std::string(error.what()).find("12 failed, e.g. disk full"), std::string::npos)
            << error.what();
    }
}

TEST(Sweep, SummaryIsTheMeanPerValueAndTheBestConfiguration) {
    const auto grid = ParseGrid(kGrid, "grid.json");
    oe3d::testing::TempDir dir;
    RunSweep(grid, dir.path(), Shard{}, 2, [](const json& config) {
        return json{{"accuracy", {{"mean", Score(config)}}}};
    });
    const auto summary = SummarizeSweep(dir.path(), "/accuracy/mean");
    EXPECT_EQ(summary.configs, 12u);
    // Fixed settings (method, folds, seed) do not vary: only the three swept parameters.
    ASSERT_EQ(summary.parameters.size(), 3u);
    // Keys in sorted order: specific_words, topics, voxel_size.
    EXPECT_EQ(summary.parameters[0].first, "specific_words");
    EXPECT_EQ(summary.parameters[2].first, "voxel_size");
    // Mean over the 6 configurations with voxel 0.02: 0.8 - 0.02 + 0.08 + 0.006 = 0.866.
    const auto& voxel = summary.parameters[2].second;
    ASSERT_EQ(voxel.size(), 2u);
    EXPECT_EQ(voxel[0].configs, 6u);
    EXPECT_NEAR(voxel[0].mean, 0.866, 1e-12);
    EXPECT_NEAR(voxel[1].mean, 0.846, 1e-12);
    const auto& topics = summary.parameters[1].second;
    EXPECT_NEAR(topics[2].mean - topics[0].mean, 0.02, 1e-12);
    EXPECT_EQ(summary.best_config["voxel_size"], 0.02);
    EXPECT_EQ(summary.best_config["topics"], 90);
    EXPECT_EQ(summary.best_config["specific_words"], 70);
    EXPECT_NEAR(summary.best, 0.8 - 0.02 + 0.09 + 0.007, 1e-12);
    EXPECT_THROW(SummarizeSweep(dir.path(), "/accuracy/missing"), FormatError);
}

}  // namespace
}  // namespace oe3d::evaluation
