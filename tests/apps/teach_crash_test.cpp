// Crash safety through the command line (issue 14): `oe3d teach` of one real view, SIGKILLed at
// a seeded random moment (start-up, feature extraction, the transaction, the commit), again
// and again. After every attempt SQLite's integrity check passes, every acknowledged teach (the
// program exited 0) is in the memory in order, a killed one is there entirely or not at all,
// and the memory answers `oe3d recognize`. The same for `oe3d compact`, which rewrites the
// whole file: after every kill the memory holds what it held and answers the same bits.
//
//
// With readers running: two `oe3d recognize` loops and an `oe3d serve` (on 127.0.0.1) read the
// memory while the teaches are killed. No reader gets an error but busy (exit 3, HTTP 503), and
// every answer is the answer of a committed state that the memory held while the reader ran
// (each state's answers recorded once the writer is gone): none comes from a half-written one.
//
// OE3D_CRASH_KILLS sets the number of kills (default 8, for ctest; 40 with readers) and
// OE3D_CRASH_SEED the kill moments' seed of the test with readers; the full run is
//   OE3D_CRASH_KILLS=1000 build-memory/tests/apps/oe3d_apps_tests --gtest_filter='*KilledTeach*'
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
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

    // Starts the program with `arguments`; its output goes to `out` and `err` (/dev/null).
    static pid_t Start(const std::vector<std::string>& arguments, const std::string& out = "",
                       const std::string& err = "") {
        std::vector<std::string> args = {OE3D_CLI_PATH};
        args.insert(args.end(), arguments.begin(), arguments.end());
        std::vector<char*> argv;
        for (auto& arg : args) argv.push_back(arg.data());
        argv.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        const int flags = O_WRONLY | O_CREAT | O_TRUNC;
        posix_spawn_file_actions_addopen(&actions, 1, out.empty() ? "/dev/null" : out.c_str(),
                                         flags, 0644);
        posix_spawn_file_actions_addopen(&actions, 2, err.empty() ? "/dev/null" : err.c_str(),
                                         flags, 0644);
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

// GET `path` from 127.0.0.1:`port` on a connection of its own (HTTP/1.0): the status and the
// body; status -1 (and the reason as body) when there is no answer.
std::pair<int, std::string> HttpGet(int port, const std::string& path) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) return {-1, std::strerror(errno)};
    timeval limit{120, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, "127.0.0.1", &address.sin_addr);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
        const std::string reason = std::strerror(errno);
        ::close(fd);
        return {-1, "connect: " + reason};
    }
    const std::string request = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) !=
        static_cast<ssize_t>(request.size())) {
        ::close(fd);
        return {-1, "send failed"};
    }
    std::string reply;
    char buffer[65536];
    ssize_t n = 0;
    // (A signal to this process, a child's end, interrupts the wait: wait again.)
    while ((n = ::recv(fd, buffer, sizeof buffer, 0)) > 0 || (n < 0 && errno == EINTR)) {
        if (n > 0) reply.append(buffer, static_cast<std::size_t>(n));
    }
    const std::string failure = n < 0 ? std::string("recv: ") + std::strerror(errno) : "closed";
    ::close(fd);
    const auto body = reply.find("\r\n\r\n");
    if (reply.compare(0, 5, "HTTP/") != 0 || body == std::string::npos || reply.size() < 12) {
        return {-1, "no HTTP answer (" + failure + "): " + reply.substr(0, 200)};
    }
    return {std::atoi(reply.c_str() + 9), reply.substr(body + 4)};
}

// What a scene's answers are in the server's JSON: each object's answer, distance and ranking
// (not the timings).
std::string SceneAnswers(const std::string& body) {
    const auto scene = nlohmann::json::parse(body);
    nlohmann::json answers = nlohmann::json::array();
    for (const auto& object : scene.at("objects")) {
        answers.push_back({object.at("index"), object.at("category"), object.at("distance"),
                           object.at("ranking")});
    }
    return answers.dump();
}

// One reader's answer and the states it may come from: the memory held `low` instances (checked)
// when the request started, and at most `high` when it ended.
struct ReaderAnswer {
    int reader = 0;
    int low = 0;
    int high = 0;
    std::string answer;
};

TEST_F(KilledTeach, ReadersMeetOnlyCommittedStatesAndNoErrorButBusy) {
    const auto data = OE3D_DATA_OR_SKIP("restaurant20");
    const auto scene = OE3D_DATA_OR_SKIP("mosd_learn/learn36.pcd");
    int kills_wanted = 40;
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
    const auto memory = (dir_ / "readers.oe3d").string();
    ASSERT_EQ(Run({"init", memory, "--method", "hybrid", "--pool", pool.string(), "--shared-words",
                   "30", "--topics", "10", "--specific-words", "10", "--colour-weight", "0.1"})
                  .code,
              0);
    for (int attempt = 0; attempt < 4; ++attempt) {
        const auto& category = categories[attempt % categories.size()];
        ASSERT_EQ(
            Run({"teach", memory, "--category", category, View(data, category, attempt)}).code, 0);
    }
    std::vector<std::string> expected = Sources(memory);
    ASSERT_EQ(expected.size(), 4u);

    // The server, on a free port of 127.0.0.1 (it prints the port), with one scene.
    const auto scenes = dir_ / "scenes";
    std::filesystem::create_directories(scenes);
    std::filesystem::create_symlink(scene, scenes / "learn36.pcd");
    const auto serve_out = (dir_ / "serve.out").string();
    const pid_t server = Start({"serve", memory, "--scenes", scenes.string(), "--port", "0",
                                "--host", "127.0.0.1", "--timeout", "30"},
                               serve_out, (dir_ / "serve.err").string());
    ASSERT_GT(server, 0);
    int port = 0;
    for (int wait = 0; wait < 600 && port == 0; ++wait) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        const std::string out = Slurp(serve_out);
        const auto at = out.find("http://127.0.0.1:");
        if (at != std::string::npos) port = std::atoi(out.c_str() + at + 17);
    }
    ASSERT_GT(port, 0) << Slurp(dir_ / "serve.err");
    const std::string scene_path = "/api/scenes/learn36.pcd";

    // Each committed state's answers (by its instance count), taken with no writer running.
    const std::string probe = View(data, "cup", 50);
    std::map<int, std::string> cli_answers;
    std::map<int, std::string> server_answers;
    const auto record_state = [&](int instances) {
        const auto answer = Run({"recognize", memory, probe, "--json"});
        ASSERT_EQ(answer.code, 0) << answer.err;
        cli_answers[instances] = answer.out;
        const auto [status, body] = HttpGet(port, scene_path);
        ASSERT_EQ(status, 200) << body;
        server_answers[instances] = SceneAnswers(body);
    };
    record_state(4);
    ASSERT_FALSE(::testing::Test::HasFatalFailure());

    // The readers: two recognize loops and one of the server's scene answers.
    std::atomic<int> known{4};  // instances the memory holds, checked, before the current attempt
    std::atomic<bool> stop{false};
    std::mutex lock;
    std::vector<ReaderAnswer> answers;
    std::vector<std::string> errors;
    std::atomic<int> busy{0};
    std::vector<std::thread> readers;
    for (int reader = 0; reader < 2; ++reader) {
        readers.emplace_back([&, reader] {
            const auto out = (dir_ / ("reader" + std::to_string(reader) + ".out")).string();
            const auto err = (dir_ / ("reader" + std::to_string(reader) + ".err")).string();
            while (!stop) {
                const int low = known;
                const pid_t child =
                    Start({"recognize", memory, probe, "--json", "--timeout", "60"}, out, err);
                int status = 0;
                if (child <= 0 || ::waitpid(child, &status, 0) != child) {
                    std::lock_guard guard(lock);
                    errors.push_back("recognize could not be run");
                    continue;
                }
                const int high = known + 1;
                const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
                std::lock_guard guard(lock);
                if (code == 0) {
                    answers.push_back({reader, low, high, Slurp(out)});
                } else if (code == 3) {
                    ++busy;
                } else {
                    errors.push_back("recognize exit " + std::to_string(code) + ": " + Slurp(err));
                }
            }
        });
    }
    readers.emplace_back([&] {
        while (!stop) {
            const int low = known;
            const auto [status, body] = HttpGet(port, scene_path);
            const int high = known + 1;
            std::lock_guard guard(lock);
            if (status == 200) {
                answers.push_back({2, low, high, SceneAnswers(body)});
            } else if (status == 503) {
                ++busy;
            } else {
                errors.push_back("serve HTTP " + std::to_string(status) + ": " +
                                 body.substr(0, 300));
            }
        }
    });

    // A teach's time with the readers running, to spread the kills over a whole teach.
    double teach_seconds = 0.0;
    for (int attempt = 4; attempt < 7; ++attempt) {
        const auto& category = categories[attempt % categories.size()];
        const auto start = std::chrono::steady_clock::now();
        const std::string view = View(data, category, attempt % 30);
        ASSERT_EQ(Run({"teach", memory, "--category", category, "--timeout", "60", view}).code, 0);
        teach_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        expected.push_back(view);
        record_state(static_cast<int>(expected.size()));
        known = static_cast<int>(expected.size());
    }

    std::uint64_t seed = 20261225;
    if (const char* text = std::getenv("OE3D_CRASH_SEED")) seed = std::strtoull(text, nullptr, 10);
    Rng rng(seed);
    int kills = 0;
    int acknowledged = 0;
    int killed_but_committed = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int attempt = 7; kills < kills_wanted; ++attempt) {
        const auto& category = categories[attempt % categories.size()];
        const std::string view = View(data, category, attempt % 30);
        const pid_t child = StartTeach(memory, category, view);
        ASSERT_GT(child, 0);
        std::this_thread::sleep_for(std::chrono::microseconds(
            static_cast<std::int64_t>(1e6 * teach_seconds * 1.2 * rng.Uniform())));
        ::kill(child, SIGKILL);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (ok) {
            ++acknowledged;
        } else {
            ASSERT_TRUE(WIFSIGNALED(status)) << "attempt " << attempt << ": status " << status;
            ++kills;
        }
        const auto sources = Sources(memory);
        ASSERT_GE(sources.size(), expected.size()) << "attempt " << attempt;
        ASSERT_TRUE(std::equal(expected.begin(), expected.end(), sources.begin()))
            << "attempt " << attempt << ": an acknowledged teach is missing";
        ASSERT_LE(sources.size(), expected.size() + 1) << "attempt " << attempt;
        if (ok) {
            ASSERT_EQ(sources.size(), expected.size() + 1) << "attempt " << attempt;
        }
        if (sources.size() == expected.size() + 1) {
            if (!ok) ++killed_but_committed;
            ASSERT_EQ(sources.back(), view);
            expected.push_back(view);
            record_state(static_cast<int>(expected.size()));
            ASSERT_FALSE(::testing::Test::HasFatalFailure());
            known = static_cast<int>(expected.size());
        }
        if (attempt % 20 == 0) {
            ASSERT_EQ(Integrity(memory), "ok") << "attempt " << attempt;
        }
        if (!ok && kills % 250 == 0) {
            std::printf(
                "[ crash    ] readers: %d kills, %zu instances, %.0f s\n", kills, expected.size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
            std::fflush(stdout);
        }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stop = true;
    for (auto& reader : readers) reader.join();
    ::kill(server, SIGTERM);
    int server_status = 0;
    ASSERT_EQ(::waitpid(server, &server_status, 0), server);
    EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0) << server_status;
    ASSERT_EQ(Integrity(memory), "ok");

    for (std::size_t e = 0; e < errors.size() && e < 5; ++e) ADD_FAILURE() << errors[e];
    EXPECT_EQ(errors.size(), 0u) << "readers got errors other than busy";
    int from_cli = 0;
    int from_server = 0;
    int of_a_later_state = 0;  // answers of the state the in-flight teach committed
    for (const auto& answer : answers) {
        const auto& states = answer.reader == 2 ? server_answers : cli_answers;
        bool found = false;
        for (int c = answer.low; c <= answer.high && !found; ++c) {
            const auto it = states.find(c);
            found = it != states.end() && it->second == answer.answer;
            if (found && c > answer.low) ++of_a_later_state;
        }
        ASSERT_TRUE(found) << "reader " << answer.reader << " answered with no committed state's "
                           << "answer (instances " << answer.low << ".." << answer.high << "):\n"
                           << answer.answer;
        (answer.reader == 2 ? from_server : from_cli)++;
    }
    EXPECT_GT(from_cli, 0);
    EXPECT_GT(from_server, 0);
    std::printf(
        "[ crash    ] readers: %d kills (%d after the commit), %d acknowledged, %zu instances, "
        "%d recognize and %d serve answers (%d of the state committed meanwhile), %d busy, %zu "
        "errors, %.1f s (a teach took %.0f ms)\n",
        kills, killed_but_committed, acknowledged, expected.size(), from_cli, from_server,
        of_a_later_state, busy.load(), errors.size(), seconds, 1000.0 * teach_seconds);
}

}  // namespace
}  // namespace oe3d::testing
