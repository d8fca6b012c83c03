// Kill -9 at random (seeded) moments while a child process teaches: after every kill the file
// passes SQLite's integrity check, every acknowledged teach is present, none is half present,
// and the memory still recognizes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "oe3d/core/random.h"
#include "oe3d/memory/memory.h"
#include "synthetic_views.h"
#include "test_data.h"

namespace oe3d::memory {
namespace {

constexpr int kViews = 200;
constexpr int kCategories = 4;

std::string CategoryOf(int view) { return "category" + std::to_string(view % kCategories); }
std::string SourceOf(int view) { return "view_" + std::to_string(view); }

// The child: teaches views [first, kViews), one transaction each, acknowledging each commit.
[[noreturn]] void TeachUntilKilled(const std::filesystem::path& path, int first, int ack_fd) {
    try {
        Memory memory = Memory::Open(path, Mode::kWrite, std::chrono::seconds(30));
        for (int i = first; i < kViews; ++i) {
            const std::vector views{testing::SyntheticView(i % kCategories, i, 16)};
            const std::vector sources{SourceOf(i)};
            memory.Teach(CategoryOf(i), views, sources);
            if (::write(ack_fd, &i, sizeof i) != sizeof i) ::_exit(3);
        }
    } catch (...) {
        ::_exit(2);
    }
    ::_exit(0);
}

std::vector<std::string> StoredSources(const std::filesystem::path& path, std::string& integrity) {
    sqlite3* db = nullptr;
    std::vector<std::string> sources;
    // Read-write, so that SQLite rolls back a hot journal the kill left behind.
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
        integrity = "cannot open";
        sqlite3_close(db);
        return sources;
    }
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &stmt, nullptr);
    integrity.clear();
    while (sqlite3_step(stmt) == SQLITE_ROW) {
        integrity += reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    sqlite3_prepare_v2(db, "SELECT source FROM instances ORDER BY id", -1, &stmt, nullptr);
    while (sqlite3_step(stmt) == SQLITE_ROW) {
        sources.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)));
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return sources;
}

TEST(MemoryCrash, KillNineAtRandomMomentsLosesNothingAcknowledged) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "crash.oe3d";
    Memory::Create(path, testing::SmallParams("hybrid"), testing::SyntheticPool(kCategories, 3));

    Rng rng(20261214);
    int acknowledged = 0;  // views 0..acknowledged-1 reported success
    int kills = 0;
    int hot_journals = 0;
    constexpr int kMaxKills = 40;
    while (acknowledged < kViews) {
        int fds[2];
        ASSERT_EQ(::pipe(fds), 0);
        // Restart from what the memory holds (a teach may have committed unacknowledged).
        std::string integrity;
        const int first = static_cast<int>(StoredSources(path, integrity).size());
        acknowledged = first;  // checked below to be the acknowledged count or one more
        const pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            ::close(fds[0]);
            TeachUntilKilled(path, first, fds[1]);
        }
        ::close(fds[1]);
        const bool kill_it = kills < kMaxKills;
        if (kill_it) {
            std::this_thread::sleep_for(std::chrono::microseconds(20000 + rng.Below(120000)));
            ::kill(child, SIGKILL);
        }
        int status = 0;
        ::waitpid(child, &status, 0);
        if (kill_it) {
            ++kills;
        } else {
            ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
        }
        int view = 0;
        while (::read(fds[0], &view, sizeof view) == sizeof view) {
            ASSERT_EQ(view, acknowledged);
            ++acknowledged;
        }
        ::close(fds[0]);
        if (std::filesystem::exists(path.string() + "-journal")) ++hot_journals;

        // A reader first: it must roll a hot journal back itself (a journal whose header was
        // not yet written is not hot and is ignored) and see the committed state.
        int loaded = 0;
        {
            Memory reader = Memory::Open(path, Mode::kRead);
            loaded = reader.agent().TotalInstances();
        }
        const auto sources = StoredSources(path, integrity);
        ASSERT_EQ(loaded, static_cast<int>(sources.size()));
        ASSERT_EQ(integrity, "ok") << "after kill " << kills;
        // Every acknowledged teach is there; at most the one in flight committed unacknowledged.
        ASSERT_GE(static_cast<int>(sources.size()), acknowledged);
        ASSERT_LE(static_cast<int>(sources.size()), acknowledged + 1);
        for (std::size_t i = 0; i < sources.size(); ++i) {
            ASSERT_EQ(sources[i], SourceOf(static_cast<int>(i)));
        }
        // The agent loads (its state agrees with the rows: nothing half present) and recognizes.
        Memory memory = Memory::Open(path, Mode::kRead);
        ASSERT_EQ(memory.agent().TotalInstances(), static_cast<int>(sources.size()));
        if (sources.size() >= kCategories) {
            const auto answer = memory.Recognize(testing::SyntheticView(1, 5000, 16));
            EXPECT_EQ(answer.ranking.size(), static_cast<std::size_t>(kCategories));
        }
    }
    EXPECT_GE(kills, 10);
    std::printf("[ crash    ] %d kills, %d left a journal file\n", kills, hot_journals);
    Memory memory = Memory::Open(path, Mode::kRead);
    EXPECT_EQ(memory.agent().TotalInstances(), kViews);
    EXPECT_EQ(memory.Recognize(testing::SyntheticView(2, 7000, 16)).category, CategoryOf(2));
}

}  // namespace
}  // namespace oe3d::memory
