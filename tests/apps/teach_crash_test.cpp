// Crash safety through the command line (issue 14): `oe3d teach` of one real view, SIGKILLed at
// a seeded random moment (start-up, feature extraction, the transaction, the commit), again
// and again. After every attempt SQLite's integrity check passes, every acknowledged teach (the
// program exited 0) is in the memory in order, a killed one is there entirely or not at all,
// and the memory answers `oe3d recognize`. The same for `oe3d compact`, which rewrites the
// whole file: after every kill the memory holds what it held and answers the same bits.
//
// OE3D_CRASH_KILLS sets the number of kills (default 8, for ctest); the full run is
//   OE3D_CRASH_KILLS=1000 build-memory/tests/apps/oe3d_apps_tests --gtest_filter='*KilledTeach*'
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_runner.h"
#include "oe3d/core/random.h"

extern char** environ;

namespace oe3d::testing {
namespace {

std::string Integrity(const std::filesystem::path& path) {
    sqlite3* db = nullptr;
    std::string result = "cannot open";
    // Read-only: the program's own open has rolled any hot journal back by now.
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
        sqlite3_stmt* stmt = nullptr;
        result.clear();
        sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &stmt, nullptr);
        while (sqlite3_step(stmt) == SQLITE_ROW) {
            result += reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
        }
        sqlite3_finalize(stmt);
    }
    sqlite3_close(db);
    return result;
}

class KilledTeach : public Cli {
  protected:
    std::vector<std::string> Sources(const std::string& memory) {
        const auto listed = Run({"instances", memory, "--json"});
        EXPECT_EQ(listed.code, 0) << listed.err;
        std::vector<std::string> sources;
        if (listed.code != 0) return sources;
        // By row id: the order they were taught in (the listing is by category).
        const auto json = nlohmann::json::parse(listed.out);
        std::vector<std::pair<std::int64_t, std::string>> rows;
        for (const auto& instance : json["instances"]) {
            rows.emplace_back(instance["id"].get<std::int64_t>(),
                              instance["source"].get<std::string>());
        }
        std::sort(rows.begin(), rows.end());
        for (auto& row : rows) sources.push_back(std::move(row.second));
        return sources;
    }

    // Starts `oe3d teach` of one view; its output goes to /dev/null.
    static pid_t StartTeach(const std::string& memory, const std::string& category,
                            const std::string& view) {
        return Start({"teach", memory, "--category", category, "--timeout", "60", view});
    }

    // Starts the program with `arguments`; its output goes to /dev/null.
    static pid_t Start(const std::vector<std::string>& arguments) {
        std::vector<std::string> args = {OE3D_CLI_PATH};
        args.insert(args.end(), arguments.begin(), arguments.end());
        std::vector<char*> argv;
        for (auto& arg : args) argv.push_back(arg.data());
        argv.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
        posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
        pid_t pid = -1;
        const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        return rc == 0 ? pid : -1;
    }
};

TEST_F(KilledTeach, EveryAcknowledgedTeachSurvivesSigkill) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    int kills_wanted = 8;
    if (const char* text = std::getenv("OE3D_CRASH_KILLS")) kills_wanted = std::atoi(text);
    ASSERT_GT(kills_wanted, 0);
    const auto pool = dir_ / "pool";
    const std::vector<std::string> categories = {"bowl", "fork", "plate", "cup"};
    for (const auto& category : categories) {
        std::filesystem::create_directories(pool / category);
        for (int i = 0; i < 3; ++i) {
            std::filesystem::create_symlink(View(data, category, 40 + i),
                                            pool / category / (std::to_string(i) + ".pcd"));
        }
    }
    const auto memory = (dir_ / "crash.oe3d").string();
    ASSERT_EQ(Run({"init", memory, "--method", "hybrid", "--pool", pool.string(), "--shared-words",
                   "30", "--topics", "10", "--specific-words", "10", "--colour-weight", "0.1"})
                  .code,
              0);
    // The teach time of this memory, to spread the kills over a whole teach.
    auto timed_teach = [&](int attempt) {
        const auto start = std::chrono::steady_clock::now();
        const auto& category = categories[attempt % categories.size()];
        EXPECT_EQ(
            Run({"teach", memory, "--category", category, View(data, category, attempt % 30)}).code,
            0);
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    double teach_seconds = 0.0;
    for (int attempt = 0; attempt < 4; ++attempt) teach_seconds = timed_teach(attempt);
    std::vector<std::string> expected = Sources(memory);
    ASSERT_EQ(expected.size(), 4u);

    Rng rng(20261216);
    int kills = 0;
    int acknowledged = 0;
    int killed_but_committed = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int attempt = 4; kills < kills_wanted; ++attempt) {
        const auto& category = categories[attempt % categories.size()];
        const std::string view = View(data, category, attempt % 30);
        const pid_t child = StartTeach(memory, category, view);
        ASSERT_GT(child, 0);
        const auto delay = std::chrono::microseconds(
            static_cast<std::int64_t>(1e6 * teach_seconds * 1.2 * rng.Uniform()));
        std::this_thread::sleep_for(delay);
        ::kill(child, SIGKILL);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (!ok) {
            ASSERT_TRUE(WIFSIGNALED(status)) << "attempt " << attempt << ": status " << status;
            ++kills;
        } else {
            ++acknowledged;
        }
        // What the memory holds: the earlier teaches, and this one if acknowledged (or killed
        // after its commit); nothing else, nothing half.
        const auto sources = Sources(memory);
        ASSERT_GE(sources.size(), expected.size()) << "attempt " << attempt;
        ASSERT_TRUE(std::equal(expected.begin(), expected.end(), sources.begin()))
            << "attempt " << attempt << ": an acknowledged teach is missing";
        if (ok) {
            ASSERT_EQ(sources.size(), expected.size() + 1) << "attempt " << attempt;
        } else {
            ASSERT_LE(sources.size(), expected.size() + 1) << "attempt " << attempt;
            if (sources.size() == expected.size() + 1) ++killed_but_committed;
        }
        if (sources.size() == expected.size() + 1) {
            ASSERT_EQ(sources.back(), view);
            expected.push_back(view);
        }
        ASSERT_EQ(Integrity(memory), "ok") << "attempt " << attempt;
        if (attempt % 10 == 0 || kills == kills_wanted) {
            const auto answer = Run({"recognize", memory, View(data, "cup", 50), "--json"});
            ASSERT_EQ(answer.code, 0) << answer.err;
            EXPECT_EQ(nlohmann::json::parse(answer.out)["results"][0]["ranking"].size(),
                      categories.size());
        }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "[ crash    ] %d kills (%d after the commit), %d acknowledged, %zu instances, "
        "%.1f s (a teach took %.0f ms)\n",
        kills, killed_but_committed, acknowledged, expected.size(), seconds,
        1000.0 * teach_seconds);
}

TEST_F(KilledTeach, CompactKilledAtAnyMomentLeavesTheMemoryAsItWas) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    int kills_wanted = 8;
    if (const char* text = std::getenv("OE3D_CRASH_KILLS")) kills_wanted = std::atoi(text);
    ASSERT_GT(kills_wanted, 0);
    const auto pool = dir_ / "pool" / "bowl";
    std::filesystem::create_directories(pool);
    for (int i = 0; i < 3; ++i) {
        std::filesystem::create_symlink(View(data, "bowl", 40 + i),
                                        pool / (std::to_string(i) + ".pcd"));
    }
    const auto memory = (dir_ / "compact.oe3d").string();
    ASSERT_EQ(Run({"init", memory, "--method", "bow", "--pool", pool.parent_path().string(),
                   "--shared-words", "30"})
                  .code,
              0);
    for (const char* category : {"bowl", "fork", "plate", "cup"}) {
        ASSERT_EQ(Run({"teach", memory, "--category", category, View(data, category, 1),
                       View(data, category, 2), View(data, category, 3)})
                      .code,
                  0);
    }
    ASSERT_EQ(Run({"forget", memory, "--category", "fork"}).code, 0);
    const auto expected = Sources(memory);
    ASSERT_EQ(expected.size(), 9u);
    const auto answer = Run({"recognize", memory, View(data, "cup", 50), "--json"});
    ASSERT_EQ(answer.code, 0) << answer.err;
    // The compaction's time on a copy, to spread the kills over a whole one.
    const auto copy = (dir_ / "copy.oe3d").string();
    std::filesystem::copy_file(memory, copy);
    const auto start = std::chrono::steady_clock::now();
    ASSERT_EQ(Run({"compact", copy}).code, 0);
    const double compact_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    Rng rng(20261217);
    int kills = 0;
    int finished = 0;
    int mid_rewrite = 0;  // killed with the rewrite under way: a journal left to roll back
    for (int attempt = 0; kills < kills_wanted; ++attempt) {
        const pid_t child = Start({"compact", memory, "--timeout", "60"});
        ASSERT_GT(child, 0);
        std::this_thread::sleep_for(std::chrono::microseconds(
            static_cast<std::int64_t>(1e6 * compact_seconds * 1.2 * rng.Uniform())));
        ::kill(child, SIGKILL);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
            ++finished;
        } else {
            ASSERT_TRUE(WIFSIGNALED(status)) << "attempt " << attempt << ": status " << status;
            ++kills;
            if (std::filesystem::exists(memory + "-journal")) ++mid_rewrite;
        }
        // The first command after a kill rolls the rewrite back (SQLite's hot journal).
        ASSERT_EQ(Sources(memory), expected) << "attempt " << attempt;
        ASSERT_EQ(Integrity(memory), "ok") << "attempt " << attempt;
        ASSERT_EQ(Run({"recognize", memory, View(data, "cup", 50), "--json"}).out, answer.out)
            << "attempt " << attempt;
    }
    std::printf(
        "[ crash    ] %d kills (%d during the rewrite), %d compactions finished (one took %.0f "
        "ms)\n",
        kills, mid_rewrite, finished, 1000.0 * compact_seconds);
}

}  // namespace
}  // namespace oe3d::testing
