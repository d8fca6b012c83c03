// I/O faults at every point of every change, the way SQLite tests itself: through the
// fault-injecting VFS (fault_vfs.h), each call an operation makes to the file system is made
// to fail in turn (an I/O error, a full disk, a file system turned read-only; that call alone,
// or from that call on), for every operation that changes a memory, done as its command does
// it (apps/oe3d/commands: init, teach, correct, forget, rename, update-topics, compact). After
// each fault point the operation has either succeeded, and the memory reopened through the
// real file system holds the change, or failed with a one-line IoError naming the file; the
// memory opens, passes SQLite's integrity check and its own (every checksum, the agent
// against the tables), and holds exactly what it held before or exactly what it holds after:
// categories, instances and a recognition's answer, bit for bit.
//
// The memory is small (three categories of two synthetic views of 16 spin images, hybrid) so
// that ctest runs every fault point; OE3D_FAULT_VIEWS=V makes it V views a category of 48 spin
// images (more chunks, more calls: the full size in docs/faults.md), and OE3D_FAULT_STRIDE=K
// tries every K-th fault point only.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>

#include "fault_vfs.h"
#include "oe3d/core/error.h"
#include "oe3d/memory/memory.h"
#include "synthetic_views.h"
#include "test_data.h"

namespace oe3d::memory {
namespace {

using testing::Fault;
using testing::FaultVfs;
using testing::SmallParams;
using testing::SyntheticPool;
using testing::SyntheticView;

constexpr std::chrono::milliseconds kTimeout{2000};

int EnvInt(const char* name, int fallback) {
    const char* text = std::getenv(name);
    return text != nullptr ? std::max(1, std::atoi(text)) : fallback;
}

// Views a category in the memory before each change, and spin images a view.
const int kViews = EnvInt("OE3D_FAULT_VIEWS", 2);
const int kKeypoints = std::getenv("OE3D_FAULT_VIEWS") != nullptr ? 48 : 16;

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::string Integrity(const std::filesystem::path& path) {
    sqlite3* db = nullptr;
    std::string result = "cannot open";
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

// What a memory holds, as every command sees it.
struct Held {
    bool exists = false;
    std::int64_t generation = 0;
    std::vector<CategoryInfo> categories;
    std::vector<InstanceInfo> instances;
    learning::Recognition answer;  // of Probe()
};

features::ViewFeatures Probe() { return SyntheticView(1, 500, kKeypoints); }

// Opens the memory through the real file system (rolling back a journal a failed change left),
// runs every check there is and returns what it holds; a failed check is a test failure.
Held Read(const std::filesystem::path& path) {
    Held held;
    held.exists = std::filesystem::exists(path);
    if (!held.exists) return held;
    Memory memory = Memory::Open(path, Mode::kRead, kTimeout);
    EXPECT_EQ(Integrity(path), "ok") << path;
    // The memory's own checks: the state's and caches' checksums, every instance's checksum
    // and shape, the agent against the category table.
    const int total = memory.agent().TotalInstances();
    held.generation = memory.Info().generation;
    held.categories = memory.Categories();
    held.instances = memory.Instances();
    EXPECT_EQ(total, static_cast<int>(held.instances.size()));
    if (!held.categories.empty()) held.answer = memory.Recognize(Probe());
    return held;
}

// The same contents; the times taught are compared for the instances `before` holds (a change
// made again is made at another time).
bool Same(const Held& a, const Held& b, const Held& before, std::string* why) {
    const auto fail = [why](const std::string& text) {
        *why = text;
        return false;
    };
    if (a.exists != b.exists) return fail("exists");
    if (!a.exists) return true;
    if (a.generation != b.generation) return fail("generation");
    if (a.categories.size() != b.categories.size()) return fail("category count");
    for (std::size_t c = 0; c < a.categories.size(); ++c) {
        if (a.categories[c].name != b.categories[c].name ||
            a.categories[c].instances != b.categories[c].instances) {
            return fail("category " + a.categories[c].name);
        }
    }
    if (a.instances.size() != b.instances.size()) return fail("instance count");
    for (std::size_t i = 0; i < a.instances.size(); ++i) {
        const auto& x = a.instances[i];
        const auto& y = b.instances[i];
        const bool old = std::any_of(before.instances.begin(), before.instances.end(),
                                     [&](const InstanceInfo& o) { return o.id == x.id; });
        if (x.id != y.id || x.category != y.category || x.ordinal != y.ordinal ||
            x.source != y.source || x.keypoints != y.keypoints || (old && x.taught != y.taught)) {
            return fail("instance " + std::to_string(x.id));
        }
    }
    const auto& p = a.answer;
    const auto& q = b.answer;
    if (p.category != q.category || !SameBits(p.distance, q.distance) ||
        p.ranking.size() != q.ranking.size()) {
        return fail("answer");
    }
    for (std::size_t r = 0; r < p.ranking.size(); ++r) {
        if (p.ranking[r].category != q.ranking[r].category ||
            !SameBits(p.ranking[r].distance, q.ranking[r].distance)) {
            return fail("answer ranking");
        }
    }
    return true;
}

void ExpectAnswerIs(Memory& memory, const Held& held) {
    Held now = held;
    now.answer = memory.Recognize(Probe());
    std::string why;
    EXPECT_TRUE(Same(now, held, held, &why)) << why;
}

// A memory of three categories of kViews views (plus, for compaction, a forgotten fourth: free
// pages to reclaim).
void MakeMemory(const std::filesystem::path& path, bool with_free_pages) {
    Memory memory =
        Memory::Create(path, SmallParams("hybrid"), SyntheticPool(3, 2, 99), "synthetic");
    const char* names[] = {"cup", "bowl", "fork", "plate"};
    for (int c = 0; c < (with_free_pages ? 4 : 3); ++c) {
        std::vector<features::ViewFeatures> views;
        std::vector<std::string> sources;
        for (int v = 0; v < kViews; ++v) {
            views.push_back(SyntheticView(c, v, kKeypoints));
            sources.push_back(std::string(names[c]) + "_" + std::to_string(v) + ".pcd");
        }
        memory.Teach(names[c], views, sources);
    }
    if (with_free_pages) memory.Forget("plate");
}

// An operation as its command does it, on the memory at `path` through `vfs`.
using Operation = std::function<void(const std::filesystem::path&, const std::string&)>;

struct Case {
    std::string name;
    bool exists_before = true;  // false: init, which creates the memory
    bool free_pages = false;
    Operation run;
    // The change is the command's last use of the memory: a failure leaves it as before (else
    // a later step may fail with the change made: init's open of the new file, update-topics'
    // info).
    bool change_is_last = true;
};

Case InitCase() {
    return {"init", false, false,
            [](const std::filesystem::path& path, const std::string& vfs) {
                Memory::Create(path, SmallParams("hybrid"), SyntheticPool(3, 2, 99), "synthetic",
                               kTimeout, vfs);
            },
            false};
}

Case TeachCase() {
    return {"teach", true, false, [](const std::filesystem::path& path, const std::string& vfs) {
                Memory memory = Memory::Open(path, Mode::kWrite, kTimeout, vfs);
                memory.Refresh();  // as LoadViewsWhileReading
                memory.Teach("bowl", std::vector{SyntheticView(1, 70, kKeypoints)},
                             std::vector<std::string>{"bowl_70.pcd"});
            }};
}

Case CorrectCase() {
    return {"correct", true, false, [](const std::filesystem::path& path, const std::string& vfs) {
                Memory memory = Memory::Open(path, Mode::kWrite, kTimeout, vfs);
                memory.Refresh();
                const auto view = SyntheticView(2, 80, kKeypoints);
                memory.Recognize(view);
                memory.Correct(view, "fork", "fork_80.pcd");
            }};
}

Case ForgetCase() {
    return {"forget", true, false, [](const std::filesystem::path& path, const std::string& vfs) {
                Memory::Open(path, Mode::kWrite, kTimeout, vfs).Forget("cup");
            }};
}

Case RenameCase() {
    return {"rename", true, false, [](const std::filesystem::path& path, const std::string& vfs) {
                Memory::Open(path, Mode::kWrite, kTimeout, vfs).Rename("fork", "spoon");
            }};
}

Case UpdateTopicsCase() {
    return {"update-topics", true, false,
            [](const std::filesystem::path& path, const std::string& vfs) {
                Memory memory = Memory::Open(path, Mode::kWrite, kTimeout, vfs);
                memory.UpdateTopics();
                memory.Info();
            },
            false};
}

Case CompactCase() {
    return {"compact", true, true, [](const std::filesystem::path& path, const std::string& vfs) {
                Memory::Open(path, Mode::kWrite, kTimeout, vfs).Compact();
            }};
}

struct Tally {
    int points = 0;
    int succeeded = 0;
    int refused = 0;
    int left_before = 0;   // refused, the memory as before
    int left_after = 0;    // refused after the change had reached the disk
    std::string after_at;  // the fault points that were so ("+": from that call on)
};

// Every fault point of `op`: each fault, once and from then on, at every call it can hit.
void TryEveryFaultPoint(const Case& op) {
    FaultVfs& vfs = FaultVfs::Get();
    oe3d::testing::TempDir dir;
    const auto before_path = dir / "before.oe3d";
    if (op.exists_before) MakeMemory(before_path, op.free_pages);
    const auto work_dir = dir / "work";
    std::filesystem::create_directories(work_dir);
    const auto work = work_dir / "memory.oe3d";
    const auto reset = [&] {
        std::filesystem::remove_all(work_dir);
        std::filesystem::create_directories(work_dir);
        if (op.exists_before) std::filesystem::copy_file(before_path, work);
    };
    reset();
    const Held before = Read(work);
    const int stride = EnvInt("OE3D_FAULT_STRIDE", 1);

    const auto started = std::chrono::steady_clock::now();
    std::printf("[ faults   ] %s:", op.name.c_str());
    for (const Fault fault : {Fault::kIoError, Fault::kDiskFull, Fault::kReadOnly}) {
        // The calls the operation makes that this fault could hit, and what it leaves.
        reset();
        vfs.Arm(fault, 0, false);
        op.run(work, FaultVfs::kName);
        const std::int64_t calls = vfs.Calls();
        const Held after = Read(work);
        std::string why;
        if (op.name != "compact") {  // compaction changes nothing a command sees
            ASSERT_FALSE(Same(before, after, before, &why)) << op.name << " changed nothing";
        }
        ASSERT_GT(calls, 0) << op.name << " " << FaultName(fault);

        Tally tally;
        for (const bool persistent : {false, true}) {
            for (std::int64_t n = 1; n <= calls; n += stride) {
                SCOPED_TRACE(op.name + ": " + FaultName(fault) + " at call " + std::to_string(n) +
                             (persistent ? " and after" : " alone"));
                reset();
                vfs.Arm(fault, n, persistent);
                bool succeeded = false;
                std::string message;
                try {
                    op.run(work, FaultVfs::kName);  // the memory closed with the fault in place
                    succeeded = true;
                } catch (const IoError& error) {
                    message = error.what();
                } catch (const std::exception& error) {
                    vfs.Disarm();
                    FAIL() << "not an IoError: " << error.what();
                }
                const std::int64_t failed = vfs.Failed();
                const std::string first_failed = vfs.FirstFailedCall();
                vfs.Disarm();
                ++tally.points;
                ASSERT_GE(failed, 1) << "the fault point was never reached";
                if (!succeeded) {
                    ++tally.refused;
                    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
                    EXPECT_EQ(message.rfind(work.string() + ": ", 0), 0)
                        << "the message does not start with the memory's name: " << message;
                }
                // Nothing but the memory (and a journal to roll back) is left in its folder.
                for (const auto& entry : std::filesystem::directory_iterator(work_dir)) {
                    const auto name = entry.path().filename().string();
                    EXPECT_TRUE(name == "memory.oe3d" || name == "memory.oe3d-journal")
                        << "left behind: " << name;
                }
                const Held now = Read(work);
                if (::testing::Test::HasFatalFailure()) return;
                std::string differs_before;
                std::string differs_after;
                const bool is_before = Same(now, before, before, &differs_before);
                const bool is_after = Same(now, after, before, &differs_after);
                if (succeeded) {
                    ++tally.succeeded;
                    ASSERT_TRUE(is_after)
                        << "succeeded but does not hold the change (" << differs_after << ")";
                } else {
                    ASSERT_TRUE(is_before || is_after)
                        << "holds neither the state before (" << differs_before << ") nor after ("
                        << differs_after << "): " << message;
                    // ... unless the failure says it could not tell.
                    ASSERT_TRUE(is_before || !op.change_is_last ||
                                message.find("could not be read back") != std::string::npos)
                        << "refused, but the change was made: " << message;
                    if (is_before) {
                        ++tally.left_before;
                    } else {
                        ++tally.left_after;
                        if (tally.left_after <= 6) {
                            tally.after_at += (tally.after_at.empty() ? "" : ", ") +
                                              std::to_string(n) + (persistent ? "+ " : " ") +
                                              first_failed;
                        } else if (tally.left_after == 7) {
                            tally.after_at += ", ...";
                        }
                    }
                }
            }
        }
        std::printf(
            " %s %lld calls, %d points (%d succeeded, %d refused: %d as before, %d as "
            "after%s%s);",
            FaultName(fault), static_cast<long long>(calls), tally.points, tally.succeeded,
            tally.refused, tally.left_before, tally.left_after,
            tally.after_at.empty() ? "" : " at ", tally.after_at.c_str());
    }
    // The memory is still usable after all that: one more teach through the real file system.
    reset();
    if (op.exists_before) {
        Memory memory = Memory::Open(work, Mode::kWrite, kTimeout);
        memory.Teach("cup", std::vector{SyntheticView(0, 90, kKeypoints)});
    }
    std::printf(" %.1f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
}

TEST(IoFaults, Init) { TryEveryFaultPoint(InitCase()); }
TEST(IoFaults, Teach) { TryEveryFaultPoint(TeachCase()); }
TEST(IoFaults, Correct) { TryEveryFaultPoint(CorrectCase()); }
TEST(IoFaults, Forget) { TryEveryFaultPoint(ForgetCase()); }
TEST(IoFaults, Rename) { TryEveryFaultPoint(RenameCase()); }
TEST(IoFaults, UpdateTopics) { TryEveryFaultPoint(UpdateTopicsCase()); }
TEST(IoFaults, Compact) { TryEveryFaultPoint(CompactCase()); }

// A reader opened before a writer died mid-commit meets the writer's hot journal at its next
// read, on a connection that cannot write: it rolls the journal back and reads the state that
// was committed, never an error (the kill tests of tests/apps found `oe3d recognize` failing
// so). The half-written file and its journal are made by SQLite itself: a transaction's pages
// flushed into the file before its commit (sqlite3_db_cacheflush), copied with the journal
// while the writer still holds its lock.
TEST(IoFaults, AReaderMeetingTheJournalOfAWriterThatDiedRollsItBack) {
    oe3d::testing::TempDir dir;
    const auto writer_path = dir / "writer.oe3d";
    const auto path = dir / "reader.oe3d";
    MakeMemory(writer_path, false);
    std::filesystem::copy_file(writer_path, path);
    const Held before = Read(path);
    Memory reader = Memory::Open(path, Mode::kRead, kTimeout);
    ASSERT_EQ(reader.Categories().size(), 3u);

    sqlite3* writer = nullptr;
    ASSERT_EQ(sqlite3_open_v2(writer_path.c_str(), &writer, SQLITE_OPEN_READWRITE, nullptr),
              SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(writer,
                           "BEGIN IMMEDIATE; DELETE FROM instances; DELETE FROM chunks; "
                           "UPDATE categories SET name = name || ' half';",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    ASSERT_EQ(sqlite3_db_cacheflush(writer), SQLITE_OK);
    const auto journal = writer_path.string() + "-journal";
    ASSERT_TRUE(std::filesystem::exists(journal));
    {
        // The half-written file over the reader's (in place: the reader keeps it open).
        std::ifstream half(writer_path, std::ios::binary);
        std::ofstream over(path, std::ios::binary | std::ios::in | std::ios::out);
        over << half.rdbuf();
    }
    std::filesystem::copy_file(journal, path.string() + "-journal");
    sqlite3_close(writer);  // rolls its own file back

    std::vector<CategoryInfo> categories;
    ASSERT_NO_THROW(categories = reader.Categories());
    ASSERT_EQ(categories.size(), 3u);
    EXPECT_EQ(categories[0].name, "cup");
    EXPECT_FALSE(std::filesystem::exists(path.string() + "-journal"));
    std::string why;
    EXPECT_TRUE(Same(Read(path), before, before, &why)) << why;
    ExpectAnswerIs(reader, before);
}

// A memory on a file system that is read-only from the start (the VFS's read-only fault at
// every call it can hit): every read works and answers as before, every change is refused with
// a one-line IoError, and the file is left byte for byte.
TEST(IoFaults, OnAReadOnlyFileSystemReadsWorkAndChangesAreRefused) {
    FaultVfs& vfs = FaultVfs::Get();
    oe3d::testing::TempDir dir;
    const auto path = dir / "m.oe3d";
    MakeMemory(path, true);
    const Held before = Read(path);
    const auto bytes = [&] {
        std::ifstream file(path, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(file), {});
    };
    const std::string original = bytes();
    vfs.Arm(Fault::kReadOnly, 1, true);
    for (const Mode mode : {Mode::kRead, Mode::kWrite}) {
        Memory memory = Memory::Open(path, mode, kTimeout, FaultVfs::kName);
        Held now;
        now.exists = true;
        now.generation = memory.Info().generation;
        now.categories = memory.Categories();
        now.instances = memory.Instances();
        now.answer = memory.Recognize(Probe());
        EXPECT_EQ(memory.agent().TotalInstances(), static_cast<int>(before.instances.size()));
        std::string why;
        EXPECT_TRUE(Same(now, before, before, &why)) << why;
    }
    for (const Case& op : {TeachCase(), CorrectCase(), ForgetCase(), RenameCase(),
                           UpdateTopicsCase(), CompactCase()}) {
        try {
            op.run(path, FaultVfs::kName);
            ADD_FAILURE() << op.name << " succeeded on a read-only file system";
        } catch (const IoError& error) {
            const std::string message = error.what();
            EXPECT_EQ(message.find('\n'), std::string::npos) << message;
            EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0) << message;
            std::printf("[ faults   ] %s on a read-only file system: %s\n", op.name.c_str(),
                        message.substr(path.string().size()).c_str());
        }
        EXPECT_EQ(bytes(), original) << op.name;
    }
    EXPECT_THROW(InitCase().run(dir / "new.oe3d", FaultVfs::kName), IoError);
    const auto failed = vfs.Failed();
    vfs.Disarm();
    EXPECT_GT(failed, 0);
    EXPECT_FALSE(std::filesystem::exists(dir / "new.oe3d"));
    EXPECT_FALSE(std::filesystem::exists(path.string() + "-journal"));
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

// The fault VFS itself: a fault it is told to inject reaches the memory as an IoError, and the
// count of calls is the same run after run (what makes every fault point reproducible).
TEST(IoFaults, TheFaultVfsCountsTheSameCallsEachRunAndItsFaultsAreSeen) {
    FaultVfs& vfs = FaultVfs::Get();
    oe3d::testing::TempDir dir;
    const auto path = dir / "m.oe3d";
    MakeMemory(path, false);
    std::vector<std::int64_t> counts;
    for (int run = 0; run < 3; ++run) {
        vfs.Arm(Fault::kIoError, 0, false);
        Memory::Open(path, Mode::kRead, kTimeout, FaultVfs::kName).Categories();
        counts.push_back(vfs.Calls());
    }
    EXPECT_EQ(counts[0], counts[1]);
    EXPECT_EQ(counts[0], counts[2]);
    vfs.Arm(Fault::kIoError, 1, true);
    EXPECT_THROW(Memory::Open(path, Mode::kRead, kTimeout, FaultVfs::kName), IoError);
    vfs.Disarm();
    EXPECT_THROW(Memory::Open(path, Mode::kRead, kTimeout, "no-such-vfs"), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::memory
