#include "oe3d/evaluation/sweep.h"

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <set>

#include "oe3d/core/error.h"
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
    std::atomic<bool> fail_on_topics_90{true};
    auto evaluate = [&](const json& config) {
        if (fail_on_topics_90 && config["topics"] == 90) throw InvalidInput("interrupted");
        ++calls;
        return json{{"accuracy", {{"mean", Score(config)}}}};
    };
    // An interrupted first attempt (one job): it stops at the first configuration with
    // K = 90; those finished before it are written and must be skipped on resuming.
    EXPECT_THROW(RunSweep(grid, dir.path(), Shard{}, 1, evaluate), InvalidInput);
    fail_on_topics_90 = false;
    const int first_calls = calls;
    EXPECT_GT(first_calls, 0);
    const auto stats = RunSweep(grid, dir.path(), Shard{}, 2, evaluate);
    EXPECT_EQ(stats.skipped, static_cast<std::size_t>(first_calls));
    EXPECT_EQ(stats.evaluated, 12u - static_cast<std::size_t>(first_calls));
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
