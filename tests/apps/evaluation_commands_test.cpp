// evaluate, sweep, sweep-summary, report and scene through the built program, on a few real
// restaurant20 categories and mOSD scenes (small and fast: a few folds, runs, configurations).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"

namespace {

using nlohmann::json;
using oe3d::testing::CliResult;
using oe3d::testing::LinesWith;
using oe3d::testing::Slurp;

class EvaluationCli : public oe3d::testing::Cli {
  protected:
    // A dataset folder of our own: `views` real restaurant20 views of each of three categories,
    // linked (nothing is written beside the data).
    std::string SmallDataset(const std::filesystem::path& data, int views = 9) {
        const auto root = dir_ / "small";
        for (const char* category : {"bowl", "fork", "plate"}) {
            std::filesystem::create_directories(root / category);
            for (int i = 0; i < views; ++i) {
                std::filesystem::create_symlink(View(data, category, i * 6),
                                                root / category / (std::to_string(i) + ".pcd"));
            }
        }
        return root.string();
    }

    // A small, fast shared dictionary (bow reads shared_words; race reads none).
    static std::vector<std::string> Small(std::vector<std::string> args) {
        for (const char* a : {"--shared-words", "20", "--threads", "2"}) args.emplace_back(a);
        return args;
    }

    std::string Cache() const { return (dir_ / "cache").string(); }
};

TEST_F(EvaluationCli, EveryLongJobHasHelpWithAnExampleAndDefaults) {
    for (const auto& command : std::vector<std::vector<std::string>>{{"evaluate"},
                                                                     {"evaluate", "crossval"},
                                                                     {"evaluate", "open-ended"},
                                                                     {"sweep"},
                                                                     {"sweep-summary"},
                                                                     {"report"},
                                                                     {"scene"},
                                                                     {"scene", "segment"},
                                                                     {"scene", "recognize"},
                                                                     {"scene", "teach"},
                                                                     {"scene", "evaluate"}}) {
        auto args = command;
        args.emplace_back("--help");
        const auto result = Run(args);
        const std::string name = command.size() > 1 ? command[0] + " " + command[1] : command[0];
        EXPECT_EQ(result.code, 0) << name;
        EXPECT_NE(result.out.find("Example:"), std::string::npos) << name;
        EXPECT_NE(result.out.find("oe3d " + name), std::string::npos) << name;
    }
    const auto crossval = Run({"evaluate", "crossval", "--help"}).out;
    EXPECT_NE(crossval.find("--folds INT=10"), std::string::npos) << crossval;
    EXPECT_NE(crossval.find("(default 90)"), std::string::npos);  // --shared-words
}

TEST_F(EvaluationCli, CrossvalPrintsAndWritesOneShapeSeedsEverythingAndReportsEachFold) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto set = SmallDataset(data);
    const auto file = (dir_ / "cv.json").string();
    const auto result =
        Run({"evaluate", "crossval", set, "--methods", "bow,race", "--folds", "3", "--seed", "2",
             "--cache", Cache(), "--json", "--out", file, "--threads", "2"});
    ASSERT_EQ(result.code, 0) << result.err;
    // --json: the result file's JSON on stdout, nothing else; --out: the same in the file.
    const json printed = json::parse(result.out);
    EXPECT_EQ(printed, json::parse(Slurp(file)));
    EXPECT_EQ(printed["format_version"], 1);
    ASSERT_EQ(printed["results"].size(), 2u);
    const auto& bow = printed["results"][0];
    EXPECT_EQ(bow["method"], "bow");
    EXPECT_EQ(printed["results"][1]["method"], "race");
    // --seed seeds the folds, the pools and the method.
    EXPECT_EQ(bow["protocol"]["seed"], 2);
    EXPECT_EQ(bow["params"]["seed"], "2");
    EXPECT_EQ(bow["fold_of_view"], printed["results"][1]["fold_of_view"]);
    EXPECT_EQ(bow["views"], 27);
    EXPECT_GT(bow["accuracy"]["mean"].get<double>(), 0.6);
    // Progress: one line per fold of each method on stderr, though it is not a terminal.
    EXPECT_EQ(LinesWith(result.err, "crossval bow: fold ").size(), 3u) << result.err;
    EXPECT_EQ(LinesWith(result.err, "crossval race: fold ").size(), 3u) << result.err;
    EXPECT_EQ(LinesWith(result.err, "fold 3/3 done").size(), 2u) << result.err;
    EXPECT_EQ(LinesWith(result.err, ", about ").size(), 4u) << result.err;  // none after the last

    // One method: the same shape; the table without --json; the same seed, the same numbers.
    const auto one_file = (dir_ / "one.json").string();
    const auto one = Run({"evaluate", "crossval", set, "--method", "bow", "--folds", "3", "--seed",
                          "2", "--cache", Cache(), "--out", one_file});
    ASSERT_EQ(one.code, 0) << one.err;
    EXPECT_NE(one.out.find("bow "), std::string::npos) << one.out;
    const json again = json::parse(Slurp(one_file));
    ASSERT_EQ(again["results"].size(), 1u);
    EXPECT_EQ(again["results"][0]["accuracy"], bow["accuracy"]);
    EXPECT_EQ(again["results"][0]["confusion"], bow["confusion"]);
}

TEST_F(EvaluationCli, OpenEndedReportsEachRunAndTheReportReadsEveryShape) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto set = SmallDataset(data);
    const auto file = (dir_ / "oe.json").string();
    const auto result = Run(Small({"evaluate", "open-ended", set, "--method", "bow", "--runs", "2",
                                   "--seed", "3", "--cache", Cache(), "--out", file}));
    ASSERT_EQ(result.code, 0) << result.err;
    const json written = json::parse(Slurp(file));
    ASSERT_EQ(written["results"].size(), 1u);
    const auto& r = written["results"][0];
    EXPECT_EQ(r["kind"], "open-ended");
    EXPECT_EQ(r["protocol"]["seed"], 3);
    EXPECT_EQ(r["params"]["seed"], "3");
    EXPECT_EQ(r["runs"].size(), 2u);
    EXPECT_EQ(LinesWith(result.err, "open-ended bow: run ").size(), 2u) << result.err;

    // The report reads the new shape and an older bare-object file alike.
    std::ofstream(dir_ / "bare.json") << r.dump();
    const auto report = Run({"report", file, (dir_ / "bare.json").string(), "--out",
                             (dir_ / "report").string(), "--json"});
    ASSERT_EQ(report.code, 0) << report.err;
    EXPECT_EQ(json::parse(report.out)["results"], 2);
    EXPECT_TRUE(std::filesystem::exists(dir_ / "report" / "index.html"));
}

// The features read from the cache one view at a time give the answers of the features held
// (--no-cache); a bad view stops either with one line naming it, or is left out.
TEST_F(EvaluationCli, CachedAndHeldFeaturesGiveOneResultAndABadViewIsNamedOrLeftOut) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto set = SmallDataset(data);
    const auto folds = [](const json& result) {
        std::vector<double> accuracies;
        for (const auto& fold : result["folds"]) accuracies.push_back(fold["accuracy"]);
        return accuracies;
    };
    const std::vector<std::string> crossval = {"evaluate", "crossval", set, "--methods",
                                               "bow,lda",  "--folds",  "3", "--json"};
    auto with_cache = crossval;
    with_cache.insert(with_cache.end(), {"--cache", Cache()});
    auto held = crossval;
    held.emplace_back("--no-cache");
    const auto cached = Run(Small(with_cache));
    ASSERT_EQ(cached.code, 0) << cached.err;
    const auto in_memory = Run(Small(held));
    ASSERT_EQ(in_memory.code, 0) << in_memory.err;
    const auto a = json::parse(cached.out)["results"], b = json::parse(in_memory.out)["results"];
    ASSERT_EQ(a.size(), 2u);
    for (std::size_t m = 0; m < 2; ++m) {
        EXPECT_EQ(folds(a[m]), folds(b[m]));
        EXPECT_EQ(a[m]["confusion"], b[m]["confusion"]);
        EXPECT_EQ(a[m]["folds"][0]["pool_rows"], b[m]["folds"][0]["pool_rows"]);
    }
    EXPECT_EQ(a[0]["protocol"]["pool_max_rows"], 1000000);

    std::ofstream(std::filesystem::path(set) / "bowl" / "bad.pcd") << "not a point cloud\n";
    for (const auto& args : {with_cache, held}) {
        const auto stopped = Run(Small(args));
        EXPECT_EQ(stopped.code, 1) << stopped.err;
        const auto last = stopped.err.substr(stopped.err.rfind('\n', stopped.err.size() - 2) + 1);
        EXPECT_NE(last.find("bad.pcd"), std::string::npos) << stopped.err;
        EXPECT_NE(last.find("1 of 28 views"), std::string::npos) << stopped.err;
        auto skip = args;
        skip.emplace_back("--skip-bad-views");
        const auto skipped = Run(Small(skip));
        ASSERT_EQ(skipped.code, 0) << skipped.err;
        const auto result = json::parse(skipped.out)["results"];
        ASSERT_EQ(result[0]["skipped_views"].size(), 1u);
        EXPECT_EQ(result[0]["skipped_views"][0]["view"], "bowl/bad.pcd");
        EXPECT_EQ(result[0]["views"], 27);
        for (std::size_t m = 0; m < 2; ++m) EXPECT_EQ(folds(result[m]), folds(a[m]));
    }
}

TEST_F(EvaluationCli, UsageErrorsNameTheProblem) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto set = SmallDataset(data, 3);
    ExpectOneLineError(Run({"evaluate", "crossval", set, "--method", "no-such", "--no-cache"}), 2,
                       "unknown method 'no-such'");
    ExpectOneLineError(Run({"evaluate", "crossval", set, "--methods", "bow,hybird", "--no-cache"}),
                       2, "hybird");
    // The older spellings are gone, not silently read: --json takes no file, --method-seed is
    // --seed.
    EXPECT_EQ(Run({"evaluate", "crossval", set, "--json", "cv.json"}).code, 2);
    EXPECT_FALSE(std::filesystem::exists(dir_ / "cv.json"));
    EXPECT_EQ(Run({"evaluate", "crossval", set, "--method-seed", "2"}).code, 2);
    EXPECT_EQ(Run({"features", View(data, "cup", 0), "--out", "-", "--keypoints", "centre"}).code,
              2);
    ExpectOneLineError(Run({"evaluate", "crossval", set, "--folds", "1", "--no-cache"}), 2,
                       "--folds");
    ExpectOneLineError(Run({"evaluate", "crossval", set, "--shared-words", "x", "--no-cache"}), 2,
                       "shared_words");
}

TEST_F(EvaluationCli, AParameterTheMethodIgnoresIsAnErrorNamingTheMethodsThatUseIt) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto set = SmallDataset(data, 3);
    const auto ignored = Run({"evaluate", "crossval", set, "--method", "bow",
                              "--specific-neighbours", "3", "--no-cache"});
    ExpectOneLineError(ignored, 2, "specific_neighbours: not used by method bow");
    EXPECT_NE(ignored.err.find("hybrid"), std::string::npos) << ignored.err;
    // With several methods, every one of them must read it.
    ExpectOneLineError(Run({"evaluate", "open-ended", set, "--methods", "hybrid,race",
                            "--specific-words", "40", "--no-cache"}),
                       2, "not used by method race");
    ExpectOneLineError(
        Run({"init", (dir_ / "m.oe3d").string(), "--method", "race", "--shared-words", "20"}), 2,
        "not used by method race");
    EXPECT_FALSE(std::filesystem::exists(dir_ / "m.oe3d"));
    ExpectOneLineError(Run({"scene", "teach", (dir_ / "s.oe3d").string(), "/no/such/scene.pcd",
                            "--labels", "0=cup", "--create", "--method", "race", "--topics", "5"}),
                       2, "not used by method race");
    EXPECT_FALSE(std::filesystem::exists(dir_ / "s.oe3d"));
    // Parameters every method reads are accepted by every method (the run then fails on the
    // missing dataset, exit 1, not on a parameter).
    for (const char* method : {"bow", "race", "hybrid"}) {
        SCOPED_TRACE(method);
        ExpectOneLineError(Run({"evaluate", "crossval", "/no/such/dataset", "--method", method,
                                "--k", "3", "--colour-weight", "0.1", "--voxel-size", "0.02"}),
                           1, "/no/such/dataset");
    }
}

TEST_F(EvaluationCli, SweepRunsEachConfigurationOnceAndSummarises) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto set = SmallDataset(data, 6);
    const auto grid = dir_ / "grid.json";
    std::ofstream(grid) << R"({"fixed": {"method": "bow", "folds": 2, "seed": 4},
                               "grid": {"shared_words": [10, 20]}})";
    const auto out = (dir_ / "sweep").string();
    const auto first = Run({"sweep", set, "--grid", grid.string(), "--out", out, "--cache", Cache(),
                            "--jobs", "2", "--threads", "1", "--json"});
    ASSERT_EQ(first.code, 0) << first.err;
    const json stats = json::parse(first.out);
    EXPECT_EQ(stats["in_shard"], 2);
    EXPECT_EQ(stats["evaluated"], 2);
    EXPECT_EQ(LinesWith(first.err, ": configuration ").size(), 2u) << first.err;
    EXPECT_EQ(LinesWith(first.err, "configuration 2/2 done (accuracy ").size(), 1u) << first.err;
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(out)) {
        const json record = json::parse(Slurp(entry.path()));
        // The grid's seed is the study's: the folds and pools and the method.
        EXPECT_EQ(record["result"]["protocol"]["seed"], 4);
        EXPECT_EQ(record["result"]["params"]["seed"], "4");
        ++files;
    }
    EXPECT_EQ(files, 2u);
    const auto resumed =
        Run({"sweep", set, "--grid", grid.string(), "--out", out, "--cache", Cache(), "--json"});
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    EXPECT_EQ(json::parse(resumed.out)["skipped"], 2);
    EXPECT_EQ(json::parse(resumed.out)["evaluated"], 0);

    const auto summary = Run({"sweep-summary", out, "--json"});
    ASSERT_EQ(summary.code, 0) << summary.err;
    const json table = json::parse(summary.out);
    EXPECT_EQ(table["configs"], 2);
    ASSERT_TRUE(table["parameters"].contains("shared_words"));
    EXPECT_EQ(table["parameters"]["shared_words"].size(), 2u);

    std::ofstream(dir_ / "bad.json") << R"({"fixed": {"method": "bwo"}, "grid": {"k": [1]}})";
    ExpectOneLineError(Run({"sweep", set, "--grid", (dir_ / "bad.json").string(), "--out", out}), 2,
                       "bwo");
    // A swept parameter the method ignores is an error before anything runs.
    std::ofstream(dir_ / "ignored.json")
        << R"({"fixed": {"method": "bow"}, "grid": {"topics": [5]}})";
    ExpectOneLineError(
        Run({"sweep", set, "--grid", (dir_ / "ignored.json").string(), "--out", out}), 2,
        "not used by method bow");
}

TEST_F(EvaluationCli, SceneTeachesWithAgentOptionsRecognizesAndEvaluates) {
    const auto scenes = OE3D_DATA_OR_SKIP("mosd_learn");
    const auto scene = (scenes / "learn0.pcd").string();
    const auto memory = (dir_ / "scene.oe3d").string();
    const auto taught =
        Run({"scene", "teach", memory, scene, "--labels", "0=box,1=other", "--create", "--method",
             "bow", "--shared-words", "12", "--seed", "5", "--json"});
    ASSERT_EQ(taught.code, 0) << taught.err;
    EXPECT_EQ(json::parse(taught.out)["taught"].size(), 2u);
    const json info = json::parse(Run({"info", memory, "--json"}).out);
    EXPECT_EQ(info["params"]["shared_words"], "12");
    EXPECT_EQ(info["params"]["seed"], "5");  // --seed: RANSAC and the new memory's method
    ExpectOneLineError(
        Run({"scene", "teach", memory, scene, "--labels", "0=box", "--shared-words", "12"}), 2,
        "--create");

    const auto recognized = Run({"scene", "recognize", memory, scene, "--seed", "5", "--json"});
    ASSERT_EQ(recognized.code, 0) << recognized.err;
    const json answers = json::parse(recognized.out);
    ASSERT_GE(answers["objects"].size(), 2u);
    EXPECT_EQ(answers["objects"][0]["category"], "box");

    const auto evaluated =
        Run({"scene", "evaluate", scene, (scenes / "learn5.pcd").string(), "--json"});
    ASSERT_EQ(evaluated.code, 0) << evaluated.err;
    EXPECT_EQ(json::parse(evaluated.out)["scenes"].size(), 2u);
    EXPECT_EQ(LinesWith(evaluated.err, "scene evaluate: scene ").size(), 2u) << evaluated.err;
}

}  // namespace
