// The memory commands through the built program, on real restaurant20 views.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"

namespace {

using oe3d::testing::Cli;
using oe3d::testing::Quote;
using oe3d::testing::Slurp;

TEST_F(Cli, EveryMemoryCommandHasHelpWithAnExample) {
    for (const char* command : {"init", "teach", "recognize", "correct", "categories", "instances",
                                "info", "forget", "rename", "update-topics", "compact"}) {
        const auto result = Run({command, "--help"});
        EXPECT_EQ(result.code, 0) << command;
        EXPECT_NE(result.out.find("Example:"), std::string::npos) << command;
        EXPECT_NE(result.out.find(std::string("oe3d ") + command), std::string::npos) << command;
    }
}

TEST_F(Cli, TeachRecognizeAndEditARaceMemory) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto memory = (dir_ / "kitchen.oe3d").string();
    ASSERT_EQ(Run({"init", memory, "--method", "race"}).code, 0);
    ExpectOneLineError(Run({"init", memory, "--method", "race"}), 1, "already exists");

    auto taught = Run({"teach", memory, "--category", "plate", View(data, "plate", 0),
                       View(data, "plate", 1), View(data, "plate", 2), "--json"});
    ASSERT_EQ(taught.code, 0) << taught.err;
    const auto json = nlohmann::json::parse(taught.out);
    EXPECT_EQ(json["category"], "plate");
    EXPECT_EQ(json["created"], true);
    EXPECT_EQ(json["category_instances"], 3);
    ASSERT_EQ(Run({"teach", memory, "--category", "cup", View(data, "cup", 0), View(data, "cup", 1),
                   View(data, "cup", 2)})
                  .code,
              0);

    const auto recognized =
        Run({"recognize", memory, View(data, "cup", 5), View(data, "plate", 5), "--json"});
    ASSERT_EQ(recognized.code, 0) << recognized.err;
    const auto answers = nlohmann::json::parse(recognized.out)["results"];
    ASSERT_EQ(answers.size(), 2u);
    EXPECT_EQ(answers[0]["category"], "cup");
    EXPECT_EQ(answers[1]["category"], "plate");
    EXPECT_EQ(answers[0]["ranking"].size(), 2u);
    EXPECT_LE(answers[0]["distance"].get<double>(),
              answers[0]["ranking"][1]["distance"].get<double>());
    // The same question twice gives the same bits (reopened memory, fresh process).
    EXPECT_EQ(
        Run({"recognize", memory, View(data, "cup", 5), View(data, "plate", 5), "--json"}).out,
        recognized.out);
    const auto text = Run({"recognize", memory, View(data, "cup", 5)});
    EXPECT_EQ(text.out.find(View(data, "cup", 5) + ": cup (distance "), 0u) << text.out;

    ASSERT_EQ(Run({"correct", memory, "--category", "mug", View(data, "mug", 0)}).code, 0);
    ASSERT_EQ(Run({"rename", memory, "mug", "beaker"}).code, 0);
    ExpectOneLineError(Run({"rename", memory, "mug", "beaker"}), 1, "no category 'mug'");
    ASSERT_EQ(Run({"forget", memory, "--category", "plate"}).code, 0);
    ExpectOneLineError(Run({"forget", memory, "--category", "plate"}), 1, "no category");
    ASSERT_EQ(Run({"update-topics", memory}).code, 0);
    // Compacting frees the forgotten category's pages and changes no answer.
    const auto answer = Run({"recognize", memory, View(data, "cup", 5), "--json"});
    const auto compacted = Run({"compact", memory, "--json"});
    ASSERT_EQ(compacted.code, 0) << compacted.err;
    const auto sizes = nlohmann::json::parse(compacted.out);
    EXPECT_EQ(sizes["memory"], memory);
    EXPECT_LT(sizes["bytes_after"].get<std::int64_t>(), sizes["bytes_before"].get<std::int64_t>());
    EXPECT_EQ(Run({"recognize", memory, View(data, "cup", 5), "--json"}).out, answer.out);
    ExpectOneLineError(Run({"compact", (dir_ / "missing.oe3d").string()}), 1,
                       "missing.oe3d: no such memory file");
    EXPECT_EQ(Run({"categories", memory}).out, "cup\t3\nbeaker\t1\n");
    const auto info = nlohmann::json::parse(Run({"info", memory, "--json"}).out);
    EXPECT_EQ(info["method"], "race");
    EXPECT_EQ(info["instances"], 4);
    EXPECT_EQ(info["params"]["method"], "race");
}

// The answer is flushed before the program ends (it skips its teardown: FinishNow), and one
// that cannot be written is an error, not a silent success.
TEST_F(Cli, AnAnswerThatCannotBeWrittenExitsOne) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto memory = (dir_ / "kitchen.oe3d").string();
    ASSERT_EQ(Run({"init", memory, "--method", "race"}).code, 0);
    ASSERT_EQ(Run({"teach", memory, "--category", "cup", View(data, "cup", 0)}).code, 0);
    const auto answered = Run({"recognize", memory, View(data, "cup", 1), "--json"});
    ASSERT_EQ(answered.code, 0) << answered.err;
    EXPECT_EQ(nlohmann::json::parse(answered.out)["results"][0]["category"], "cup");
    const auto err = dir_ / "full.err";
    const std::string command = Quote(OE3D_CLI_PATH) + " recognize " + Quote(memory) + " " +
                                Quote(View(data, "cup", 1)) + " > /dev/full 2> " +
                                Quote(err.string());
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1);
    EXPECT_NE(Slurp(err).find("cannot write the output"), std::string::npos) << Slurp(err);
}

TEST_F(Cli, HybridMemoryWithAPoolAndParameterOptions) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    // A small pool: a few real views, linked into a dataset folder of our own.
    const auto pool = dir_ / "pool";
    for (const char* category : {"bowl", "fork", "plate"}) {
        std::filesystem::create_directories(pool / category);
        for (int i = 0; i < 3; ++i) {
            std::filesystem::create_symlink(View(data, category, 10 + i),
                                            pool / category / (std::to_string(i) + ".pcd"));
        }
    }
    const auto memory = (dir_ / "h.oe3d").string();
    const auto init = Run({"init", memory, "--method", "hybrid", "--pool", pool.string(),
                           "--shared-words", "20", "--topics", "8", "--specific-words", "6",
                           "--gibbs-iterations", "5", "--seed", "3", "--json"});
    ASSERT_EQ(init.code, 0) << init.err;
    EXPECT_EQ(nlohmann::json::parse(init.out)["pool_views"], 9);
    const auto info = nlohmann::json::parse(Run({"info", memory, "--json"}).out);
    EXPECT_EQ(info["params"]["shared_words"], "20");
    EXPECT_EQ(info["params"]["topics"], "8");
    EXPECT_EQ(info["params"]["seed"], "3");
    ASSERT_EQ(
        Run({"teach", memory, "--category", "bowl", View(data, "bowl", 0), View(data, "bowl", 1)})
            .code,
        0);
    ASSERT_EQ(
        Run({"teach", memory, "--category", "fork", View(data, "fork", 0), View(data, "fork", 1)})
            .code,
        0);
    const auto answer = Run({"recognize", memory, View(data, "fork", 7), "--json"});
    ASSERT_EQ(answer.code, 0) << answer.err;
    EXPECT_EQ(nlohmann::json::parse(answer.out)["results"][0]["category"], "fork");
    ExpectOneLineError(Run({"init", dir_ / "x.oe3d", "--method", "hybrid"}), 2, "--pool");
}

TEST_F(Cli, BadInputIsAOneLineErrorAndLeavesTheMemoryUntouched) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto memory = (dir_ / "m.oe3d").string();
    ASSERT_EQ(Run({"init", memory, "--method", "race"}).code, 0);
    ASSERT_EQ(Run({"teach", memory, "--category", "cup", View(data, "cup", 0)}).code, 0);
    const std::string before = Slurp(memory);

    std::ofstream(dir_ / "junk.pcd") << "this is not a point cloud\n";
    // One bad view among good ones: nothing is written.
    ExpectOneLineError(Run({"teach", memory, "--category", "cup", View(data, "cup", 1),
                            (dir_ / "junk.pcd").string()}),
                       1, "junk.pcd");
    ExpectOneLineError(Run({"teach", memory, "--category", "cup", (dir_ / "none.pcd").string()}), 1,
                       "none.pcd");
    ExpectOneLineError(Run({"recognize", memory, (dir_ / "none.pcd").string()}), 1, "none.pcd");
    ExpectOneLineError(Run({"teach", memory, "--category", "unknown", View(data, "cup", 1)}), 2,
                       "reserved");
    ExpectOneLineError(
        Run({"teach", memory, "--category", "cup", "--timeout", "-1", View(data, "cup", 1)}), 2,
        "--timeout");
    // Usage errors (unknown option or command, missing or malformed argument) exit with 2.
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"teach", memory, "--no-such-option"},
             {"teach", memory, View(data, "cup", 1)},
             {"recognize", memory},
             {"recognize", memory, "--top", "x", View(data, "cup", 1)},
             {"instances", memory, "--no-such-option"},
             {"no-such-command", memory},
             {}}) {
        const auto result = Run(args);
        EXPECT_EQ(result.code, 2) << (args.empty() ? "(none)" : args[0]) << ": " << result.err;
        EXPECT_FALSE(result.err.empty());
    }
    EXPECT_EQ(Slurp(memory), before);

    // A memory whose state fails its checksum: a bad view is still the error named (the views
    // are read while the memory is), a good one gets the memory's error; nothing is written.
    const auto broken = (dir_ / "broken.oe3d").string();
    std::filesystem::copy_file(memory, broken);
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open_v2(broken.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    ASSERT_EQ(
        sqlite3_exec(db, "UPDATE state SET checksum = checksum + 1", nullptr, nullptr, nullptr),
        SQLITE_OK);
    sqlite3_close(db);
    const std::string broken_bytes = Slurp(broken);
    ExpectOneLineError(Run({"teach", broken, "--category", "cup", (dir_ / "none.pcd").string()}), 1,
                       "none.pcd");
    ExpectOneLineError(Run({"recognize", broken, (dir_ / "none.pcd").string()}), 1, "none.pcd");
    ExpectOneLineError(Run({"teach", broken, "--category", "cup", View(data, "cup", 1)}), 1,
                       "fails its checksum");
    ExpectOneLineError(Run({"recognize", broken, View(data, "cup", 1)}), 1, "fails its checksum");
    ExpectOneLineError(Run({"correct", broken, "--category", "cup", View(data, "cup", 1)}), 1,
                       "fails its checksum");
    EXPECT_TRUE(Slurp(broken) == broken_bytes);

    // Files that are not memories are refused, and stay as they were.
    ExpectOneLineError(Run({"info", (dir_ / "junk.pcd").string()}), 1, "not an oe3d memory");
    ExpectOneLineError(Run({"categories", (dir_ / "missing.oe3d").string()}), 1, "no such");
    EXPECT_FALSE(std::filesystem::exists(dir_ / "missing.oe3d"));
    std::ofstream(dir_ / "empty.oe3d").flush();
    ExpectOneLineError(
        Run({"teach", (dir_ / "empty.oe3d").string(), "--category", "cup", View(data, "cup", 1)}),
        1, "empty file");
    EXPECT_EQ(std::filesystem::file_size(dir_ / "empty.oe3d"), 0u);
}

TEST_F(Cli, InstancesListsWhatWasTaught) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto memory = (dir_ / "m.oe3d").string();
    ASSERT_EQ(Run({"init", memory, "--method", "race"}).code, 0);
    ASSERT_EQ(Run({"teach", memory, "--category", "plate", View(data, "plate", 0),
                   View(data, "plate", 1)})
                  .code,
              0);
    ASSERT_EQ(Run({"correct", memory, "--category", "cup", View(data, "cup", 0)}).code, 0);

    const auto listed = Run({"instances", memory, "--json"});
    ASSERT_EQ(listed.code, 0) << listed.err;
    const auto instances = nlohmann::json::parse(listed.out)["instances"];
    ASSERT_EQ(instances.size(), 3u);
    const std::vector<std::pair<std::string, std::string>> expected = {
        {"plate", View(data, "plate", 0)},
        {"plate", View(data, "plate", 1)},
        {"cup", View(data, "cup", 0)}};
    for (std::size_t i = 0; i < expected.size(); ++i) {
        SCOPED_TRACE(i);
        EXPECT_EQ(instances[i]["category"], expected[i].first);
        EXPECT_EQ(instances[i]["source"], expected[i].second);
        EXPECT_EQ(instances[i]["ordinal"], i == 1 ? 1 : 0);
        EXPECT_EQ(instances[i]["taught"].get<std::string>().size(), 24u);
        // As many keypoints as `oe3d features` finds in the view (one CSV row each).
        const auto csv = dir_ / "features.csv";
        ASSERT_EQ(Run({"features", expected[i].second, "--out", csv.string()}).code, 0);
        const std::string rows = Slurp(csv);
        EXPECT_EQ(instances[i]["keypoints"].get<long>(),
                  std::count(rows.begin(), rows.end(), '\n') - 1);
    }
    EXPECT_LT(instances[0]["id"].get<long>(), instances[1]["id"].get<long>());

    // Text: one tab-separated line per instance, the source last.
    const auto cups = Run({"instances", memory, "--category", "cup"});
    ASSERT_EQ(cups.code, 0) << cups.err;
    EXPECT_EQ(cups.out, std::to_string(instances[2]["id"].get<long>()) + "\tcup\t" +
                            std::to_string(instances[2]["keypoints"].get<long>()) + "\t" +
                            instances[2]["taught"].get<std::string>() + "\t" +
                            View(data, "cup", 0) + "\n");
    ExpectOneLineError(Run({"instances", memory, "--category", "mug"}), 1, "no category 'mug'");
}

TEST_F(Cli, ASecondWriterExitsThreeAfterTheTimeout) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto memory = (dir_ / "m.oe3d").string();
    ASSERT_EQ(Run({"init", memory, "--method", "race"}).code, 0);
    sqlite3* holder = nullptr;
    ASSERT_EQ(sqlite3_open_v2(memory.c_str(), &holder, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(holder, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
    ExpectOneLineError(
        Run({"teach", memory, "--category", "cup", "--timeout", "0.3", View(data, "cup", 0)}), 3,
        "busy");
    // Readers are not blocked by a writer that has not started committing.
    EXPECT_EQ(Run({"categories", memory}).code, 0);
    sqlite3_exec(holder, "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_close(holder);
    EXPECT_EQ(Run({"teach", memory, "--category", "cup", View(data, "cup", 0)}).code, 0);
}

}  // namespace
