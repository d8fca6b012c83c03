#include "oe3d/memory/memory.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>
#include <thread>
#include <tuple>

#include "../../src/memory/store.h"
#include "oe3d/core/bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/core/random.h"
#include "synthetic_views.h"
#include "test_data.h"

namespace oe3d::memory {
namespace {

using testing::SmallParams;
using testing::SyntheticPool;
using testing::SyntheticView;

std::vector<char> ReadBytes(const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(file), {}};
}

void WriteBytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Runs `sql` on the file with SQLite itself, behind the memory's back.
void Exec(const std::filesystem::path& path, const std::string& sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    sqlite3_close(db);
}

// Flips one byte in the middle of a blob, leaving its checksum as it was.
void CorruptBlob(const std::filesystem::path& path, const char* table, const char* column,
                 std::int64_t rowid) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    sqlite3_blob* blob = nullptr;
    ASSERT_EQ(sqlite3_blob_open(db, "main", table, column, rowid, 1, &blob), SQLITE_OK);
    const int offset = sqlite3_blob_bytes(blob) / 2;
    unsigned char byte = 0;
    ASSERT_EQ(sqlite3_blob_read(blob, &byte, 1, offset), SQLITE_OK);
    byte ^= 0x5a;
    ASSERT_EQ(sqlite3_blob_write(blob, &byte, 1, offset), SQLITE_OK);
    sqlite3_blob_close(blob);
    sqlite3_close(db);
}

// Turns a current memory into what the code of an older schema version wrote: version 2 (until
// 2026-12-16: the state and caches contents whole in their rows, no chunks table) or version 1
// (also no caches table).
void MakeVersion(const std::filesystem::path& path, int version) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    for (const char* table : {"state", "caches"}) {
        sqlite3_stmt* stmt = nullptr;
        const std::string select = std::string("SELECT blob FROM ") + table + " WHERE id = 1";
        ASSERT_EQ(sqlite3_prepare_v2(db, select.c_str(), -1, &stmt, nullptr), SQLITE_OK);
        ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
        const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt, 0));
        const std::vector<std::uint8_t> manifest_bytes(data, data + sqlite3_column_bytes(stmt, 0));
        sqlite3_finalize(stmt);
        ByteReader manifest(manifest_bytes, "manifest");
        manifest.ExpectHeader("OEMF", 1);
        const auto length = manifest.Get<std::uint64_t>();
        std::vector<std::uint8_t> content;
        for (const std::int64_t id : manifest.GetArray<std::int64_t>()) {
            ASSERT_EQ(
                sqlite3_prepare_v2(db, "SELECT bytes FROM chunks WHERE id = ?", -1, &stmt, nullptr),
                SQLITE_OK);
            sqlite3_bind_int64(stmt, 1, id);
            ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
            const auto* chunk = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt, 0));
            content.insert(content.end(), chunk, chunk + sqlite3_column_bytes(stmt, 0));
            sqlite3_finalize(stmt);
        }
        ASSERT_EQ(content.size(), length);
        const std::string update = std::string("UPDATE ") + table + " SET blob = ? WHERE id = 1";
        ASSERT_EQ(sqlite3_prepare_v2(db, update.c_str(), -1, &stmt, nullptr), SQLITE_OK);
        sqlite3_bind_blob(stmt, 1, content.data(), static_cast<int>(content.size()),
                          SQLITE_TRANSIENT);
        ASSERT_EQ(sqlite3_step(stmt), SQLITE_DONE);
        sqlite3_finalize(stmt);
    }
    const std::string sql = version == 1
                                ? "DROP TABLE chunks; DROP TABLE caches; PRAGMA user_version = 1;"
                                : "DROP TABLE chunks; PRAGMA user_version = 2;";
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    ASSERT_EQ(sqlite3_exec(db, "VACUUM", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
}

void ExpectSameRecognition(const learning::Recognition& a, const learning::Recognition& b) {
    EXPECT_EQ(a.category, b.category);
    EXPECT_TRUE(SameBits(a.distance, b.distance)) << a.distance << " vs " << b.distance;
    ASSERT_EQ(a.ranking.size(), b.ranking.size());
    for (std::size_t i = 0; i < a.ranking.size(); ++i) {
        EXPECT_EQ(a.ranking[i].category, b.ranking[i].category);
        EXPECT_TRUE(SameBits(a.ranking[i].distance, b.ranking[i].distance));
    }
}

// A memory with three categories of three views each.
Memory MakeTaught(const std::filesystem::path& path, const std::string& method) {
    Memory memory = Memory::Create(path, SmallParams(method), SyntheticPool(3, 3), "synthetic");
    const char* names[] = {"cup", "bowl", "fork"};
    for (int c = 0; c < 3; ++c) {
        std::vector<features::ViewFeatures> views;
        std::vector<std::string> sources;
        for (int v = 0; v < 3; ++v) {
            views.push_back(SyntheticView(c, v));
            sources.push_back(std::string(names[c]) + "_" + std::to_string(v) + ".pcd");
        }
        const auto result = memory.Teach(names[c], views, sources);
        EXPECT_TRUE(result.created);
        EXPECT_EQ(result.category_instances, 3);
        EXPECT_EQ(result.instance_ids.size(), 3u);
    }
    return memory;
}

class RoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(RoundTrip, ReopenedMemoryRecognizesBitForBit) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "kitchen.oe3d";
    std::vector<learning::Recognition> before;
    {
        Memory memory = MakeTaught(path, GetParam());
        for (int q = 0; q < 4; ++q)
            before.push_back(memory.Recognize(SyntheticView(q % 3, 50 + q)));
        // Learning worked at all: better than chance (4/3) with these tiny parameters.
        int right = 0;
        const char* names[] = {"cup", "bowl", "fork"};
        for (int q = 0; q < 4; ++q) right += before[q].category == names[q % 3];
        EXPECT_GE(right, 2) << GetParam();
    }
    for (const Mode mode : {Mode::kRead, Mode::kWrite}) {
        Memory reopened = Memory::Open(path, mode);
        EXPECT_EQ(reopened.params().method.method, GetParam());
        for (int q = 0; q < 4; ++q) {
            ExpectSameRecognition(before[q], reopened.Recognize(SyntheticView(q % 3, 50 + q)));
        }
    }
}

// The threads a memory runs with (Memory::SetThreads) change no answer and nothing it stores.
TEST_P(RoundTrip, ThreadsChangeNoAnswerAndNothingStored) {
    oe3d::testing::TempDir dir;
    struct Run {
        std::vector<learning::Recognition> answers;
        std::vector<std::uint8_t> state;
        std::vector<std::uint8_t> caches;
    };
    std::vector<Run> runs;
    for (const int threads : {-1, 1, 2, 0}) {
        const auto path = dir / ("threads" + std::to_string(threads + 1) + ".oe3d");
        Run run;
        {
            Memory memory =
                Memory::Create(path, SmallParams(GetParam()), SyntheticPool(3, 3), "synthetic");
            memory.SetThreads(threads);
            const char* names[] = {"cup", "bowl", "fork"};
            for (int c = 0; c < 3; ++c) {
                const std::vector views = {SyntheticView(c, 0), SyntheticView(c, 1)};
                memory.Teach(names[c], views);
            }
            memory.Teach("cup", std::vector{SyntheticView(0, 2)});
            for (int q = 0; q < 4; ++q) {
                run.answers.push_back(memory.Recognize(SyntheticView(q % 3, 50 + q)));
            }
        }
        auto store = detail::Store::Open(path, false, 1000);
        store.BeginRead();
        const auto state = store.State();
        const auto caches = store.Caches(store.Generation());
        ASSERT_TRUE(caches.has_value());
        run.state.assign(state.begin(), state.end());
        run.caches.assign(caches->begin(), caches->end());
        store.Commit();
        runs.push_back(std::move(run));
    }
    for (std::size_t r = 1; r < runs.size(); ++r) {
        for (std::size_t q = 0; q < runs[0].answers.size(); ++q) {
            ExpectSameRecognition(runs[0].answers[q], runs[r].answers[q]);
        }
        EXPECT_TRUE(runs[r].state == runs[0].state) << "run " << r;
        EXPECT_TRUE(runs[r].caches == runs[0].caches) << "run " << r;
    }
    Memory memory = Memory::Open(dir / "threads0.oe3d", Mode::kRead);
    EXPECT_THROW(memory.SetThreads(-2), InvalidArgument);
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, RoundTrip, ::testing::ValuesIn(representation::MethodNames()),
                         [](const auto& param_info) {
                             std::string name = param_info.param;
                             for (auto& c : name) c = c == '-' ? '_' : c;
                             return name;
                         });

// A memory written in the old format (schema 1: no caches, the agent recomputed from the
// spin images at every open) opens and recognizes as before, untouched; its first change makes
// it version 2, after which it answers exactly as a memory that was always version 2.
class OldVersions : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

// A memory of schema version 1 or 2 opens read-only and read-write, recognizes bit for bit as it
// did and is left byte for byte unchanged; its first change makes it the current version, after
// which it answers bit for bit as a memory that was always current.
TEST_P(OldVersions, OpenUnchangedAndAreUpgradedAtTheirFirstChange) {
    const auto& [method, version] = GetParam();
    oe3d::testing::TempDir dir;
    const auto old_path = dir / "old.oe3d";
    const auto new_path = dir / "new.oe3d";
    const std::vector more{SyntheticView(0, 20)};
    std::vector<learning::Recognition> before;
    std::vector<learning::Recognition> after;
    {
        Memory memory = MakeTaught(old_path, method);
        for (int q = 0; q < 3; ++q) before.push_back(memory.Recognize(SyntheticView(q, 60 + q)));
        MakeTaught(new_path, method).Teach("cup", more);
        Memory reference = Memory::Open(new_path, Mode::kRead);
        for (int q = 0; q < 3; ++q) after.push_back(reference.Recognize(SyntheticView(q, 60 + q)));
    }
    MakeVersion(old_path, version);
    const auto bytes = ReadBytes(old_path);
    for (const Mode mode : {Mode::kRead, Mode::kWrite}) {
        Memory memory = Memory::Open(old_path, mode);
        EXPECT_EQ(memory.Info().schema_version, version);
        if (version == 1) {
            EXPECT_EQ(memory.Info().caches_bytes, 0);
        } else {
            EXPECT_GT(memory.Info().caches_bytes, 0);
        }
        for (int q = 0; q < 3; ++q) {
            ExpectSameRecognition(before[q], memory.Recognize(SyntheticView(q, 60 + q)));
        }
        EXPECT_EQ(memory.Instances().size(), 9u);
    }
    EXPECT_EQ(ReadBytes(old_path), bytes);  // reading never writes, whatever the version

    {
        Memory memory = Memory::Open(old_path, Mode::kWrite);
        memory.Teach("cup", more);
        EXPECT_EQ(memory.Info().schema_version, kSchemaVersion);
    }
    Memory upgraded = Memory::Open(old_path, Mode::kRead);
    EXPECT_EQ(upgraded.Info().schema_version, kSchemaVersion);
    EXPECT_GT(upgraded.Info().caches_bytes, 0);
    for (int q = 0; q < 3; ++q) {
        ExpectSameRecognition(after[q], upgraded.Recognize(SyntheticView(q, 60 + q)));
    }
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, OldVersions,
                         ::testing::Combine(::testing::ValuesIn(representation::MethodNames()),
                                            ::testing::Values(1, 2)),
                         [](const auto& param_info) {
                             std::string name = std::get<0>(param_info.param);
                             for (auto& c : name) c = c == '-' ? '_' : c;
                             return name + "_version" +
                                    std::to_string(std::get<1>(param_info.param));
                         });

// Recognition reads the state and the caches, not the instances' spin images (but for race);
// a change reads and checks those it needs first (hybrid's teach: every instance, its generic
// half recomputes them all; forget and rename: every instance), and refuses a corrupted one
// with the file left as it was.
TEST(Memory, SpinImagesAreCheckedBeforeAnythingUsesThem) {
    oe3d::testing::TempDir dir;
    for (const std::string method : {"hybrid", "race"}) {
        SCOPED_TRACE(method);
        const auto path = dir / (method + ".oe3d");
        learning::Recognition before;
        {
            Memory memory = MakeTaught(path, method);
            before = memory.Recognize(SyntheticView(1, 70));
        }
        CorruptBlob(path, "instances", "features", 2);
        const auto bytes = ReadBytes(path);
        auto expect_refused = [&](auto&& call) {
            try {
                call();
                ADD_FAILURE() << "accepted a corrupted instance";
            } catch (const FormatError& error) {
                EXPECT_NE(std::string(error.what()).find("instance 2 fails its checksum"),
                          std::string::npos)
                    << error.what();
            }
        };
        if (method == "race") {
            expect_refused(
                [&] { Memory::Open(path, Mode::kRead).Recognize(SyntheticView(1, 70)); });
        } else {
            Memory reader = Memory::Open(path, Mode::kRead);
            ExpectSameRecognition(before, reader.Recognize(SyntheticView(1, 70)));
            expect_refused([&] { (void)reader.agent(); });
        }
        Memory writer = Memory::Open(path, Mode::kWrite);
        // hybrid: the writer recognizes without the spin images, then must read them to change.
        if (method == "hybrid") (void)writer.Recognize(SyntheticView(1, 70));
        expect_refused([&] { writer.Teach("cup", std::vector{SyntheticView(0, 8)}); });
        expect_refused([&] { writer.Forget("fork"); });
        expect_refused([&] { writer.Rename("fork", "spoon"); });
        EXPECT_EQ(ReadBytes(path), bytes);
        EXPECT_FALSE(std::filesystem::exists(path.string() + "-journal"));
    }
}

// A teach reads the features of no other instance when its method does not need them (bow:
// the shared dictionary never changes): a corrupted instance of another category is not read
// (and the memory then answers as one that was taught the same without the corruption), while
// what needs every instance still refuses it.
// The chunk ids of `table`'s manifest (schema 3).
std::vector<std::int64_t> ManifestChunks(const std::filesystem::path& path, const char* table) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    const std::string select = std::string("SELECT blob FROM ") + table + " WHERE id = 1";
    EXPECT_EQ(sqlite3_prepare_v2(db, select.c_str(), -1, &stmt, nullptr), SQLITE_OK);
    EXPECT_EQ(sqlite3_step(stmt), SQLITE_ROW);
    const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt, 0));
    const std::vector<std::uint8_t> bytes(data, data + sqlite3_column_bytes(stmt, 0));
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    ByteReader manifest(bytes, "manifest");
    manifest.ExpectHeader("OEMF", 1);
    (void)manifest.Get<std::uint64_t>();
    return manifest.GetArray<std::int64_t>();
}

// How many of `after`'s chunks `before` does not hold.
std::size_t AddedChunks(const std::vector<std::int64_t>& before,
                        const std::vector<std::int64_t>& after) {
    std::size_t added = 0;
    for (const auto id : after) {
        added += std::find(before.begin(), before.end(), id) == before.end() ? 1 : 0;
    }
    return added;
}

// A memory at `path` and `twin`, an agent in memory, taught the same: `categories` categories
// ("category0", ...) of `views` synthetic views each.
Memory CreateTaughtWithTwin(const std::filesystem::path& path, const learning::AgentParams& params,
                            const FeatureMatrix& pool, learning::Agent& twin, int categories,
                            int views) {
    Memory memory = Memory::Create(path, params, pool, "synthetic");
    for (int c = 0; c < categories; ++c) {
        std::vector<features::ViewFeatures> taught;
        for (int v = 0; v < views; ++v) taught.push_back(SyntheticView(c % 3, 10 * c + v, 80));
        memory.Teach("category" + std::to_string(c), taught);
        twin.Teach("category" + std::to_string(c), taught);
    }
    return memory;
}

// A change hands the store the contents it read (or last wrote), and the chunks of what it left
// as it was are reused without being hashed again (StoreTest below counts them); whether the
// memory was just opened or taught before in the same process, what it stores (each content
// checked whole on reading) is exactly what an agent taught the same views in memory saves.
TEST(Memory, AChangeReusesTheChunksOfWhatItLeftAsItWas) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "bow.oe3d";
    const auto params = SmallParams("bow");
    const auto pool = SyntheticPool(3, 3);
    learning::Agent twin(params, pool);
    CreateTaughtWithTwin(path, params, pool, twin, 40, 10);
    const std::vector more{SyntheticView(1, 9001, 80)};
    {
        Memory memory = Memory::Open(path, Mode::kWrite);
        memory.Teach("category17", more);  // just opened: the contents it read
        memory.Teach("category23", more);  // the contents it wrote
        memory.Teach("category40", more);  // a new category at the end
    }
    for (const char* name : {"category17", "category23", "category40"}) twin.Teach(name, more);
    Memory reopened = Memory::Open(path, Mode::kRead);
    for (int c = 0; c < 3; ++c) {
        ExpectSameRecognition(reopened.Recognize(SyntheticView(c, 77, 80)),
                              twin.Recognize(SyntheticView(c, 77, 80)));
    }
    const auto& agent = reopened.agent();
    ByteWriter state_a, state_b, caches_a, caches_b;
    agent.Save(state_a);
    twin.Save(state_b);
    agent.SaveCaches(caches_a);
    twin.SaveCaches(caches_b);
    EXPECT_EQ(state_a.bytes(), state_b.bytes());
    EXPECT_EQ(caches_a.bytes(), caches_b.bytes());
}

// The number of free pages SQLite keeps in the file.
std::int64_t FreePages(const std::filesystem::path& path) {
    sqlite3* db = nullptr;
    std::int64_t pages = -1;
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
        sqlite3_stmt* stmt = nullptr;
        sqlite3_prepare_v2(db, "PRAGMA freelist_count", -1, &stmt, nullptr);
        if (sqlite3_step(stmt) == SQLITE_ROW) pages = sqlite3_column_int64(stmt, 0);
        sqlite3_finalize(stmt);
    }
    sqlite3_close(db);
    return pages;
}

TEST(Memory, CompactFreesThePagesAndChangesNothingItHolds) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "hybrid.oe3d";
    const auto params = SmallParams("hybrid");
    const auto pool = SyntheticPool(3, 3);
    learning::Agent twin(params, pool);
    Memory memory = CreateTaughtWithTwin(path, params, pool, twin, 12, 6);
    for (int c = 0; c < 12; c += 2) {
        memory.Forget("category" + std::to_string(c));
        twin.Forget("category" + std::to_string(c));
    }
    const auto before = memory.Info();
    ASSERT_GT(FreePages(path), 0);
    // Another connection's read transaction holds the shared lock: the rewrite waits for it,
    // then gives up with BusyError and leaves the file as it was.
    {
        sqlite3* holder = nullptr;
        ASSERT_EQ(sqlite3_open_v2(path.c_str(), &holder, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
        ASSERT_EQ(sqlite3_exec(holder, "BEGIN; SELECT count(*) FROM instances;", nullptr, nullptr,
                               nullptr),
                  SQLITE_OK);
        Memory blocked = Memory::Open(path, Mode::kWrite, std::chrono::milliseconds(200));
        EXPECT_THROW(blocked.Compact(), BusyError);
        sqlite3_exec(holder, "ROLLBACK", nullptr, nullptr, nullptr);
        sqlite3_close(holder);
        EXPECT_EQ(memory.Info().file_bytes, before.file_bytes);
    }
    EXPECT_THROW(Memory::Open(path, Mode::kRead).Compact(), InvalidArgument);

    const auto result = memory.Compact();
    EXPECT_EQ(result.bytes_before, before.file_bytes);
    EXPECT_LT(result.bytes_after, result.bytes_before);
    EXPECT_EQ(FreePages(path), 0);
    const auto after = memory.Info();
    EXPECT_EQ(after.file_bytes, result.bytes_after);
    EXPECT_EQ(after.generation, before.generation);  // not a change: readers need not re-read
    EXPECT_EQ(after.instances, before.instances);
    EXPECT_EQ(after.state_bytes, before.state_bytes);
    EXPECT_EQ(after.caches_bytes, before.caches_bytes);
    // The same answers from the loaded agent, from a fresh open, and after a teach that reuses
    // the chunks of the rewritten file.
    for (int c = 0; c < 3; ++c) {
        ExpectSameRecognition(memory.Recognize(SyntheticView(c, 77, 80)),
                              twin.Recognize(SyntheticView(c, 77, 80)));
        ExpectSameRecognition(Memory::Open(path, Mode::kRead).Recognize(SyntheticView(c, 77, 80)),
                              twin.Recognize(SyntheticView(c, 77, 80)));
    }
    const std::vector more{SyntheticView(1, 9001, 80)};
    memory.Teach("category3", more);
    twin.Teach("category3", more);
    Memory reopened = Memory::Open(path, Mode::kRead);
    ExpectSameRecognition(reopened.Recognize(SyntheticView(2, 78, 80)),
                          twin.Recognize(SyntheticView(2, 78, 80)));
    ByteWriter state_a, state_b, caches_a, caches_b;
    reopened.agent().Save(state_a);
    twin.Save(state_b);
    reopened.agent().SaveCaches(caches_a);
    twin.SaveCaches(caches_b);
    EXPECT_EQ(state_a.bytes(), state_b.bytes());
    EXPECT_EQ(caches_a.bytes(), caches_b.bytes());
}

TEST(Memory, ATeachReadsOnlyTheInstancesItNeeds) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "bow.oe3d";
    const auto twin_path = dir / "twin.oe3d";
    { MakeTaught(path, "bow"); }
    { MakeTaught(twin_path, "bow"); }
    CorruptBlob(path, "instances", "features", 2);  // cup's third view
    const std::vector more{SyntheticView(2, 11)};
    Memory memory = Memory::Open(path, Mode::kWrite);
    Memory twin = Memory::Open(twin_path, Mode::kWrite);
    EXPECT_EQ(memory.Teach("fork", more).category_instances, 4);
    EXPECT_EQ(memory.Teach("cup", more).category_instances, 4);
    twin.Teach("fork", more);
    twin.Teach("cup", more);
    ExpectSameRecognition(twin.Recognize(SyntheticView(0, 70)),
                          Memory::Open(path, Mode::kRead).Recognize(SyntheticView(0, 70)));
    try {
        memory.Forget("bowl");
        ADD_FAILURE() << "forget accepted a corrupted instance";
    } catch (const FormatError& error) {
        EXPECT_NE(std::string(error.what()).find("instance 2 fails its checksum"),
                  std::string::npos)
            << error.what();
    }
    EXPECT_EQ(Memory::Open(path, Mode::kRead).Categories().size(), 3u);
}

TEST(Memory, CorruptedCachesAreRefusedAndStaleOnesIgnored) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "m.oe3d";
    learning::Recognition before;
    {
        Memory memory = MakeTaught(path, "hybrid");
        before = memory.Recognize(SyntheticView(2, 70));
    }
    const auto good = ReadBytes(path);
    CorruptBlob(path, "caches", "blob", 1);
    const auto bytes = ReadBytes(path);
    for (const Mode mode : {Mode::kRead, Mode::kWrite}) {
        Memory memory = Memory::Open(path, mode);
        EXPECT_THROW(memory.Recognize(SyntheticView(2, 70)), FormatError);
        if (mode == Mode::kWrite) {
            EXPECT_THROW(memory.Teach("cup", std::vector{SyntheticView(0, 8)}), FormatError);
        }
    }
    EXPECT_EQ(ReadBytes(path), bytes);

    // A corrupted chunk of the caches (the last written) fails the caches' checksum.
    WriteBytes(path, good);
    {
        sqlite3* db = nullptr;
        ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
        sqlite3_stmt* stmt = nullptr;
        sqlite3_prepare_v2(db, "SELECT max(id) FROM chunks", -1, &stmt, nullptr);
        ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
        const std::int64_t last = sqlite3_column_int64(stmt, 0);
        sqlite3_finalize(stmt);
        sqlite3_close(db);
        CorruptBlob(path, "chunks", "bytes", last);
    }
    try {
        Memory::Open(path, Mode::kRead).Recognize(SyntheticView(2, 70));
        ADD_FAILURE() << "a corrupted chunk was accepted";
    } catch (const FormatError& error) {
        EXPECT_NE(std::string(error.what()).find("fails its checksum"), std::string::npos)
            << error.what();
    }

    // Caches written for another generation (as no oe3d writes them) are not used.
    WriteBytes(path, good);
    Exec(path, "UPDATE caches SET generation = generation - 1");
    CorruptBlob(path, "caches", "blob", 1);
    ExpectSameRecognition(before, Memory::Open(path, Mode::kRead).Recognize(SyntheticView(2, 70)));
}

TEST(Memory, InstancesListEveryTaughtView) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "m.oe3d";
    Memory memory = MakeTaught(path, "bow");
    features::ViewFeatures no_positions = SyntheticView(1, 30, 17);
    no_positions.keypoints.resize(0, 3);
    memory.Teach("bowl", std::span(&no_positions, 1));
    const auto all = memory.Instances();
    ASSERT_EQ(all.size(), 10u);
    const char* names[] = {"cup", "bowl", "fork"};
    std::size_t at = 0;
    for (int c = 0; c < 3; ++c) {
        const int count = c == 1 ? 4 : 3;
        for (int v = 0; v < count; ++v, ++at) {
            SCOPED_TRACE(at);
            EXPECT_EQ(all[at].category, names[c]);
            EXPECT_EQ(all[at].ordinal, v);
            EXPECT_EQ(all[at].source,
                      v < 3 ? std::string(names[c]) + "_" + std::to_string(v) + ".pcd" : "");
            EXPECT_EQ(all[at].keypoints, v < 3 ? 24 : 17);
            EXPECT_EQ(all[at].taught.size(), 24u) << all[at].taught;  // 2026-12-14T17:02:03.123Z
        }
    }
    EXPECT_LT(all[0].id, all[1].id);
    const auto bowls = memory.Instances("bowl");
    ASSERT_EQ(bowls.size(), 4u);
    EXPECT_EQ(bowls[0].id, all[3].id);
    EXPECT_THROW(memory.Instances("spoon"), InvalidInput);
}

TEST(Memory, EditsPersistAndMatchAFreshAgent) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "m.oe3d";
    {
        Memory memory = MakeTaught(path, "hybrid");
        memory.Correct(SyntheticView(1, 9), "bowl", "bowl_9.pcd");
        memory.Rename("fork", "spoon");
        memory.Forget("cup");
        memory.UpdateTopics();
        EXPECT_THROW(memory.Forget("cup"), InvalidInput);
        EXPECT_THROW(memory.Rename("bowl", "spoon"), InvalidInput);
        EXPECT_THROW(memory.Teach("unknown", std::vector{SyntheticView(0, 0)}), InvalidArgument);
        EXPECT_THROW(memory.Teach("", std::vector{SyntheticView(0, 0)}), InvalidArgument);
    }
    Memory memory = Memory::Open(path, Mode::kRead);
    const auto categories = memory.Categories();
    ASSERT_EQ(categories.size(), 2u);
    EXPECT_EQ(categories[0].name, "bowl");
    EXPECT_EQ(categories[0].instances, 4);
    EXPECT_EQ(categories[1].name, "spoon");
    EXPECT_EQ(categories[1].instances, 3);
    EXPECT_EQ(memory.agent().TotalInstances(), 7);
    const auto info = memory.Info();
    EXPECT_EQ(info.method, "hybrid");
    EXPECT_EQ(info.instances, 7);
    EXPECT_EQ(info.generation, 7);  // 3 teaches, correct, rename, forget, update-topics
    EXPECT_EQ(info.pool, "synthetic");
    EXPECT_GT(info.state_bytes, 0);
    EXPECT_GT(info.caches_bytes, 0);
    EXPECT_EQ(memory.Recognize(SyntheticView(2, 77)).category, "spoon");
    EXPECT_THROW(memory.Teach("x", std::vector{SyntheticView(0, 0)}), InvalidArgument);
}

TEST(Memory, RefusesBadViewsBeforeWriting) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "m.oe3d";
    Memory memory = MakeTaught(path, "bow");
    const auto bytes = ReadBytes(path);
    features::ViewFeatures wrong_bins = SyntheticView(0, 0, 10, 100);
    features::ViewFeatures empty;
    empty.spin_images.resize(0, 153);
    EXPECT_THROW(memory.Teach("cup", std::vector{SyntheticView(0, 1), wrong_bins}),
                 InvalidArgument);
    EXPECT_THROW(memory.Teach("cup", std::vector{empty}), InvalidInput);
    EXPECT_THROW(memory.Recognize(wrong_bins), InvalidArgument);
    EXPECT_EQ(ReadBytes(path), bytes);
}

TEST(Memory, CreateNeverOverwritesAndOpenNeverCreates) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "m.oe3d";
    WriteBytes(path, {'h', 'i'});
    EXPECT_THROW(Memory::Create(path, SmallParams("race"), {}), InvalidInput);
    EXPECT_EQ(ReadBytes(path), (std::vector<char>{'h', 'i'}));
    EXPECT_THROW(Memory::Open(dir / "missing.oe3d", Mode::kWrite), IoError);
    EXPECT_FALSE(std::filesystem::exists(dir / "missing.oe3d"));
    auto bad = SmallParams("hybrid");
    bad.method.topics = 0;
    EXPECT_THROW(Memory::Create(dir / "n.oe3d", bad, SyntheticPool(3, 3)), InvalidArgument);
    EXPECT_FALSE(std::filesystem::exists(dir / "n.oe3d"));
    // Only the one file remains beside it: no temporary or journal left over.
    Memory::Create(dir / "ok.oe3d", SmallParams("race"), {});
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 2);
}

// A memory with nothing taught yet gives its agent (with every instance's features: none), as
// `oe3d scene recognize` asks for it, and recognizes nothing.
TEST(Memory, AnEmptyMemoryGivesItsAgent) {
    oe3d::testing::TempDir dir;
    for (const auto& method : representation::MethodNames()) {
        const auto path = dir / (method + ".oe3d");
        Memory::Create(path, SmallParams(method), SyntheticPool(3, 2), "synthetic");
        for (const Mode mode : {Mode::kRead, Mode::kWrite}) {
            Memory memory = Memory::Open(path, mode);
            EXPECT_EQ(memory.agent().TotalInstances(), 0) << method;
            EXPECT_TRUE(memory.Recognize(SyntheticView(0, 1)).ranking.empty()) << method;
        }
    }
}

// Each bad file is refused with a one-line FormatError (or IoError) and left byte for byte.
TEST(Memory, BadFilesAreRefusedAndLeftUntouched) {
    oe3d::testing::TempDir dir;
    const auto good = dir / "good.oe3d";
    MakeTaught(good, "hybrid");
    const auto good_bytes = ReadBytes(good);
    ASSERT_GT(good_bytes.size(), 8192u);

    std::vector<std::pair<std::string, std::vector<char>>> cases;
    cases.push_back({"empty", {}});
    cases.push_back({"text", std::vector<char>{'n', 'o', 't', ' ', 'a', ' ', 'd', 'b', '\n'}});
    cases.push_back({"truncated_header", {good_bytes.begin(), good_bytes.begin() + 60}});
    cases.push_back(
        {"truncated_half", {good_bytes.begin(), good_bytes.begin() + good_bytes.size() / 2}});
    {
        auto newer = good_bytes;
        newer[63] = static_cast<char>(kSchemaVersion + 1);  // user_version, big-endian
        cases.push_back({"newer_schema", newer});
    }
    {
        auto other = good_bytes;
        other[68] = 0;  // application_id
        cases.push_back({"other_application", other});
    }
    {
        auto corrupted = good_bytes;
        for (std::size_t i = corrupted.size() / 4; i < corrupted.size() * 3 / 4; i += 7) {
            corrupted[i] = static_cast<char>(corrupted[i] ^ 0x5a);
        }
        cases.push_back({"corrupted", corrupted});
    }
    for (const auto& [name, bytes] : cases) {
        SCOPED_TRACE(name);
        const auto path = dir / (name + ".oe3d");
        WriteBytes(path, bytes);
        for (const Mode mode : {Mode::kRead, Mode::kWrite}) {
            try {
                Memory memory = Memory::Open(path, mode);
                memory.Recognize(SyntheticView(0, 5));
                if (mode == Mode::kWrite) memory.Teach("cup", std::vector{SyntheticView(0, 6)});
                ADD_FAILURE() << "accepted";
            } catch (const FormatError& error) {
                const std::string message = error.what();
                EXPECT_EQ(message.find('\n'), std::string::npos);
                EXPECT_NE(message.find(path.string()), std::string::npos) << message;
            }
        }
        EXPECT_EQ(ReadBytes(path), bytes);
        EXPECT_FALSE(std::filesystem::exists(path.string() + "-journal"));
    }
}

TEST(Memory, SecondWriterGetsBusyErrorAfterTimeout) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "m.oe3d";
    MakeTaught(path, "race");
    sqlite3* holder = nullptr;
    ASSERT_EQ(sqlite3_open_v2(path.c_str(), &holder, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(holder, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
    Memory memory = Memory::Open(path, Mode::kWrite, std::chrono::milliseconds(200));
    const auto start = std::chrono::steady_clock::now();
    try {
        memory.Teach("cup", std::vector{SyntheticView(0, 7)});
        ADD_FAILURE() << "no BusyError";
    } catch (const BusyError& error) {
        EXPECT_NE(std::string(error.what()).find("busy"), std::string::npos);
    }
    const auto waited = std::chrono::steady_clock::now() - start;
    EXPECT_GE(waited, std::chrono::milliseconds(150));
    EXPECT_LT(waited, std::chrono::seconds(5));
    // Readers still see the committed state while a writer holds the reserved lock.
    EXPECT_EQ(memory.Recognize(SyntheticView(1, 70)).category, "bowl");
    sqlite3_exec(holder, "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_close(holder);
    EXPECT_EQ(memory.Teach("cup", std::vector{SyntheticView(0, 7)}).category_instances, 4);
}

// Two writers and a reader on separate connections: every teach lands exactly once, the
// reader always sees a consistent state, and the writers see each other's changes.
TEST(Memory, TwoWritersAndAReader) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "m.oe3d";
    MakeTaught(path, "bow");
    constexpr int kTeaches = 8;
    std::atomic<bool> done{false};
    std::atomic<int> reads{0};
    std::string failure;
    auto writer = [&](int category, const std::string& name) {
        // The writers start once the reader has answered (at most 30 s): on a loaded machine
        // they could otherwise finish before the reader's first recognition.
        const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        while (reads.load() == 0 && std::chrono::steady_clock::now() < give_up) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        try {
            Memory memory = Memory::Open(path, Mode::kWrite, std::chrono::seconds(30));
            for (int i = 0; i < kTeaches; ++i) {
                memory.Teach(name, std::vector{SyntheticView(category, 100 + i)});
            }
        } catch (const std::exception& error) {
            failure = error.what();
        }
    };
    std::thread reader([&] {
        try {
            Memory memory = Memory::Open(path, Mode::kRead, std::chrono::seconds(30));
            while (!done) {
                const auto answer = memory.Recognize(SyntheticView(0, 60));
                EXPECT_EQ(answer.ranking.size(), 3u);
                EXPECT_EQ(memory.agent().Categories().size(), 3u);
                ++reads;
            }
        } catch (const std::exception& error) {
            failure = error.what();
        }
    });
    std::thread a(writer, 0, "cup");
    std::thread b(writer, 1, "bowl");
    a.join();
    b.join();
    done = true;
    reader.join();
    EXPECT_EQ(failure, "");
    EXPECT_GT(reads.load(), 0);
    Memory memory = Memory::Open(path, Mode::kRead);
    EXPECT_EQ(memory.agent().InstanceCount("cup"), 3 + kTeaches);
    EXPECT_EQ(memory.agent().InstanceCount("bowl"), 3 + kTeaches);
    EXPECT_EQ(memory.Info().generation, 3 + 2 * kTeaches);
}

// A view's ESF is stored with it (view encoding version 2); a view without one is written in
// the version 1 layout and reads back with an empty ESF; a memory whose method reads ESF
// refuses a view without it, naming the view, and stores nothing.
TEST(ViewEncoding, StoresTheEsfAndKeepsViewsWithoutOneInTheOldLayout) {
    oe3d::testing::TempDir dir;
    {
        Memory memory = MakeTaught(dir / "esf.oe3d", "esf");
        const auto stored = memory.agent().method().Instance(0, 1);
        EXPECT_EQ(stored.esf, SyntheticView(0, 1).esf);  // read back from the file
        auto bare = SyntheticView(0, 7);
        bare.esf = Vector();
        const std::string sources[] = {"bare.pcd"};
        try {
            memory.Teach("cup", std::span(&bare, 1), sources);
            ADD_FAILURE() << "a view without ESF was taught to the esf method";
        } catch (const InvalidInput& error) {
            EXPECT_NE(std::string(error.what()).find("bare.pcd: no ESF histogram"),
                      std::string::npos)
                << error.what();
        }
        EXPECT_EQ(memory.Instances("cup").size(), 3u);
    }
    Memory memory = Memory::Create(dir / "bow.oe3d", SmallParams("bow"), SyntheticPool(3, 3), "p");
    auto view = SyntheticView(1, 2);
    view.esf = Vector();
    memory.Teach("bowl", std::span(&view, 1));
    Memory reopened = Memory::Open(dir / "bow.oe3d", Mode::kRead);
    const auto& back = reopened.agent().method().Instance(0, 0);
    EXPECT_EQ(back.esf.size(), 0);
    EXPECT_TRUE((back.spin_images.array() == view.spin_images.array()).all());
}

// A view's radius is stored with it (view encoding version 3, with or without an ESF
// histogram); a memory with the size channel on answers after a reopen exactly as before it.
TEST(ViewEncoding, StoresTheRadiusAndTheSizeChannelAnswersTheSameAfterAReopen) {
    oe3d::testing::TempDir dir;
    auto params = SmallParams("bow");
    params.size_weight = 0.4;
    const auto path = dir / "size.oe3d";
    auto sized = [](int category, int view) {
        auto features = SyntheticView(category, view);
        features.radius =
            0.05f + 0.02f * static_cast<float>(category) + 0.001f * static_cast<float>(view % 5);
        if (view % 2 == 1) features.esf = Vector();  // version 3 without ESF
        return features;
    };
    std::vector<double> before;
    {
        Memory memory = Memory::Create(path, params, SyntheticPool(3, 3), "synthetic");
        for (int c = 0; c < 3; ++c) {
            std::vector<features::ViewFeatures> views;
            for (int v = 0; v < 4; ++v) views.push_back(sized(c, v));
            memory.Teach("c" + std::to_string(c), views);
        }
        for (int q = 0; q < 3; ++q) before.push_back(memory.Recognize(sized(q, 20 + q)).distance);
    }
    Memory memory = Memory::Open(path, Mode::kWrite);
    for (int q = 0; q < 3; ++q) EXPECT_EQ(memory.Recognize(sized(q, 20 + q)).distance, before[q]);
    EXPECT_GT(memory.agent().Scales().size, 0.0);
    EXPECT_NE(memory.agent().Scales().size, 1.0);
    // Teaching reads the stored instances back: their radii and ESF came through the file.
    memory.Teach("c0", std::vector{sized(0, 30)});
    const auto& back = memory.agent().method().Instance(0, 1);
    EXPECT_EQ(back.radius, sized(0, 1).radius);
    EXPECT_EQ(back.esf.size(), 0);
    EXPECT_EQ(memory.agent().method().Instance(0, 2).esf, sized(0, 2).esf);
}

// A content of megabytes is read into memory aligned for huge pages (AllocateLarge) and
// comes back exactly; small ones use the ordinary allocator.
TEST(StoreTest, AContentOfMegabytesReadsBackExactlyIntoHugePageMemory) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "store.oe3d";
    Rng rng(9);
    std::vector<std::uint8_t> state((6 << 20) + 12345);
    for (auto& byte : state) byte = static_cast<std::uint8_t>(rng.Below(256));
    const std::vector<std::uint8_t> caches(1000, 3);
    detail::Store::CreateFile(path, {{"method", "bow"}, {"generation", "0"}}, {}, state, caches);
    auto store = detail::Store::Open(path, false, 1000);
    store.BeginRead();
    const detail::Content read = store.State();
    const auto small = store.Caches(0);
    store.Commit();
    EXPECT_TRUE(std::equal(read.begin(), read.end(), state.begin(), state.end()));
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(read.data()) % (2u << 20), 0u);
    ASSERT_TRUE(small.has_value());
    EXPECT_TRUE(std::equal(small->begin(), small->end(), caches.begin(), caches.end()));
    // Copies and moves keep the allocator's pairing of allocation and release.
    detail::Content copy = read;
    detail::Content moved = std::move(copy);
    EXPECT_TRUE(moved == read);
}

// The store reuses the chunks of the previous content that lie wholly within what the new one
// shares with it at its start or its end (2 MB of seeded bytes, ~50 chunks): a change in the
// middle, an insertion, an append and a content that shrinks each add at most the chunks
// around the change, and reading gives the new content exactly; a previous content that is
// not the stored one (other length) is not used.
TEST(StoreTest, ReusesTheChunksOfTheUnchangedStartAndEnd) {
    oe3d::testing::TempDir dir;
    const auto path = dir / "store.oe3d";
    Rng rng(5);
    std::vector<std::uint8_t> content(2 << 20);
    for (auto& byte : content) byte = static_cast<std::uint8_t>(rng.Below(256));
    const std::vector<std::uint8_t> caches(100, 7);
    detail::Store::CreateFile(path, {{"method", "bow"}, {"generation", "0"}}, {}, content, caches);
    auto store = detail::Store::Open(path, true, 1000);
    const auto chunks = [&] { return ManifestChunks(path, "state"); };
    ASSERT_GE(chunks().size(), 20u);
    auto change = [&](std::vector<std::uint8_t> next, std::span<const std::uint8_t> previous,
                      std::size_t most_added) {
        const auto before = chunks();
        store.BeginWrite();
        store.SetState(next, previous);
        store.Commit();
        EXPECT_LE(AddedChunks(before, chunks()), most_added);
        store.BeginRead();
        const auto read = store.State();
        store.Commit();
        EXPECT_TRUE(std::equal(read.begin(), read.end(), next.begin(), next.end()));
        return next;
    };
    // The stored chunks' hashes made wrong behind the store's back: found by content they would
    // all be written again, so the few added show that the unchanged ones were taken as they
    // are (reading checks the whole content, not the hash column).
    Exec(path, "UPDATE chunks SET hash = hash + 1");
    auto next = content;
    next[next.size() / 2] ^= 0xff;  // one byte in the middle
    content = change(next, content, 2);
    next = content;
    next.insert(next.begin() + 700000, 333, 9);  // an insertion
    content = change(next, content, 2);
    next = content;
    next.insert(next.end(), 5000, 1);  // an append
    content = change(next, content, 2);
    next = content;
    next.erase(next.begin() + 100000, next.begin() + 400000);  // a cut
    content = change(next, content, 2);
    next = content;
    next[10] ^= 1;  // the first chunk
    content = change(next, content, 2);
    const std::vector<std::uint8_t> other(content.size() + 1, 0);
    next = content;
    next[1500000] ^= 1;
    content = change(next, other, chunks().size() + 1);  // not the stored content: no reuse
    next = content;
    content = change(next, content, 0);  // unchanged: every chunk reused
}

// A content handed over in pieces: the checksum of the pieces is the whole content's however it
// is cut; a piece that lies within the previous content's memory is known unchanged without
// comparing or hashing it (the hash column made wrong again), the rest around it is compared at
// the start and the end; and reading gives the content exactly.
TEST(StoreTest, ReusesTheChunksOfPiecesHeldWhereThePreviousContentLies) {
    Rng rng(6);
    std::vector<std::uint8_t> sample(3001);
    for (auto& byte : sample) byte = static_cast<std::uint8_t>(rng.Below(256));
    for (const std::size_t cuts : {1u, 2u, 5u, 40u}) {
        std::vector<std::span<const std::uint8_t>> pieces;
        std::size_t at = 0;
        for (std::size_t k = 0; k < cuts; ++k) {
            const std::size_t end =
                k + 1 == cuts ? sample.size() : at + rng.Below(sample.size() - at + 1);
            pieces.emplace_back(sample.data() + at, end - at);
            at = end;
        }
        EXPECT_EQ(detail::Checksum(pieces), detail::Checksum(sample)) << cuts;
    }

    oe3d::testing::TempDir dir;
    const auto path = dir / "store.oe3d";
    auto content = std::make_shared<std::vector<std::uint8_t>>(2 << 20);
    for (auto& byte : *content) byte = static_cast<std::uint8_t>(rng.Below(256));
    detail::Store::CreateFile(path, {{"method", "bow"}, {"generation", "0"}}, {}, *content,
                              std::vector<std::uint8_t>(100, 7));
    auto store = detail::Store::Open(path, true, 1000);
    const auto chunks = [&] { return ManifestChunks(path, "state"); };
    ASSERT_GE(chunks().size(), 20u);
    Exec(path, "UPDATE chunks SET hash = hash + 1");
    const std::span<const std::uint8_t> old(*content);
    // A new header, the first 700 KB held, 5,000 new bytes, the rest held but for its last 10
    // bytes, which are copied (equal: found by comparing the end).
    std::vector<std::uint8_t> header(64, 3);
    std::vector<std::uint8_t> inserted(5000, 4);
    std::vector<std::uint8_t> end(old.end() - 10, old.end());
    const std::vector<std::span<const std::uint8_t>> next = {
        header, old.subspan(0, 700000), inserted, old.subspan(700000, old.size() - 700010), end};
    std::vector<std::uint8_t> expected;
    for (const auto piece : next) expected.insert(expected.end(), piece.begin(), piece.end());
    const auto before = chunks();
    const std::span<const std::uint8_t> previous[] = {old};
    store.BeginWrite();
    store.SetState(next, previous);
    store.Commit();
    EXPECT_LE(AddedChunks(before, chunks()), 4u);  // around the header and the insertion
    store.BeginRead();
    const auto read = store.State();
    store.Commit();
    EXPECT_TRUE(std::equal(read.begin(), read.end(), expected.begin(), expected.end()));
}

}  // namespace
}  // namespace oe3d::memory
