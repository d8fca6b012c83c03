// Teach and recognize latency of a memory at 20 categories x 10 instances (real restaurant20
// views, the paper's default hybrid parameters), through the library and through the command
// line (process start-up included), the time to open a memory, and bytes on disk per instance.
// The *VersionOne benchmarks run on a copy of the memory in the schema 1 format (no caches: the
// agent is recomputed from every instance's spin images at each open), for comparison.
//
//   build-mem/benchmarks/memory/oe3d_memory_benchmark --benchmark_min_time=0.3
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/memory/memory.h"
#include "test_data.h"

namespace {

using oe3d::memory::Memory;
using oe3d::memory::Mode;

constexpr int kCategories = 20;
constexpr int kInstances = 10;

struct Setup {
    oe3d::testing::TempDir dir;
    std::filesystem::path memory_path;
    std::filesystem::path version_one_path;  // the same memory in the schema 1 format
    std::vector<std::vector<oe3d::features::ViewFeatures>> extra;  // per category, unseen views
    std::vector<std::string> extra_paths;
    bool ok = false;
};

oe3d::features::ViewFeatures Extract(const std::filesystem::path& path,
                                     const oe3d::features::FeatureParams& params) {
    return oe3d::features::ExtractFeatures(oe3d::io::LoadCloud(path), params);
}

// Turns a current memory into what schema version 1 wrote: the state content whole in its row
// (not in chunks), no caches and no chunks tables.
bool MakeVersionOne(const std::filesystem::path& path) {
    sqlite3* db = nullptr;
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
        sqlite3_close(db);
        return false;
    }
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db, "SELECT blob FROM state WHERE id = 1", -1, &stmt, nullptr);
    bool ok = sqlite3_step(stmt) == SQLITE_ROW;
    std::vector<std::uint8_t> manifest_bytes;
    if (ok) {
        const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt, 0));
        manifest_bytes.assign(data, data + sqlite3_column_bytes(stmt, 0));
    }
    sqlite3_finalize(stmt);
    std::vector<std::uint8_t> content;
    if (ok) {
        oe3d::ByteReader manifest(manifest_bytes, "manifest");
        manifest.ExpectHeader("OEMF", 1);
        (void)manifest.Get<std::uint64_t>();
        for (const std::int64_t id : manifest.GetArray<std::int64_t>()) {
            sqlite3_prepare_v2(db, "SELECT bytes FROM chunks WHERE id = ?", -1, &stmt, nullptr);
            sqlite3_bind_int64(stmt, 1, id);
            ok = ok && sqlite3_step(stmt) == SQLITE_ROW;
            if (ok) {
                const auto* chunk = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt, 0));
                content.insert(content.end(), chunk, chunk + sqlite3_column_bytes(stmt, 0));
            }
            sqlite3_finalize(stmt);
        }
    }
    if (ok) {
        sqlite3_prepare_v2(db, "UPDATE state SET blob = ? WHERE id = 1", -1, &stmt, nullptr);
        sqlite3_bind_blob(stmt, 1, content.data(), static_cast<int>(content.size()),
                          SQLITE_TRANSIENT);
        ok = sqlite3_step(stmt) == SQLITE_DONE;
        sqlite3_finalize(stmt);
    }
    ok = ok && sqlite3_exec(db,
                            "DROP TABLE chunks; DROP TABLE caches; PRAGMA user_version = 1; "
                            "VACUUM;",
                            nullptr, nullptr, nullptr) == SQLITE_OK;
    sqlite3_close(db);
    return ok;
}

// Built once: a hybrid memory taught views 0..9 of each category, pool = views 40..44.
Setup& Shared() {
    static Setup* setup = [] {
        auto* s = new Setup;
        const auto root = oe3d::testing::FindData("restaurant20");
        if (!root) return s;
        const auto dataset = oe3d::io::LoadDataset(*root);
        oe3d::learning::AgentParams params;
        std::vector<std::vector<std::filesystem::path>> by_category(dataset.categories.size());
        for (const auto& view : dataset.views) by_category[view.category].push_back(view.path);
        auto view_path = [&](int c, int i) {
            const auto& name = dataset.categories[c];
            return *root / name / (name + "_" + std::to_string(i) + ".pcd");
        };
        std::vector<oe3d::features::ViewFeatures> pool_views;
        Eigen::Index rows = 0;
        for (int c = 0; c < kCategories; ++c) {
            for (int i = 40; i < 45; ++i) {
                pool_views.push_back(Extract(view_path(c, i), params.features));
                rows += pool_views.back().spin_images.rows();
            }
        }
        oe3d::FeatureMatrix pool(rows, params.features.Bins());
        Eigen::Index at = 0;
        for (const auto& view : pool_views) {
            pool.middleRows(at, view.spin_images.rows()) = view.spin_images;
            at += view.spin_images.rows();
        }
        s->memory_path = s->dir / "bench.oe3d";
        Memory memory = Memory::Create(s->memory_path, params, pool, "restaurant20 views 40-44");
        s->extra.resize(kCategories);
        for (int c = 0; c < kCategories; ++c) {
            std::vector<oe3d::features::ViewFeatures> views;
            for (int i = 0; i < kInstances; ++i) {
                views.push_back(Extract(view_path(c, i), params.features));
            }
            memory.Teach(dataset.categories[c], views);
            for (int i = 50; i < 52; ++i) {
                s->extra[c].push_back(Extract(view_path(c, i), params.features));
                s->extra_paths.push_back(view_path(c, i).string());
            }
        }
        s->version_one_path = s->dir / "version1.oe3d";
        std::filesystem::copy_file(s->memory_path, s->version_one_path);
        s->ok = MakeVersionOne(s->version_one_path);
        return s;
    }();
    return *setup;
}

// A copy of the shared memory, so that teaching benchmarks do not grow it for the others.
std::filesystem::path CopyOfMemory(const std::string& name) {
    const auto copy = Shared().dir / name;
    std::filesystem::remove(copy);
    std::filesystem::copy_file(Shared().memory_path, copy);
    return copy;
}

void BM_LibraryRecognize(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    Memory memory = Memory::Open(Shared().memory_path, Mode::kRead);
    memory.agent();
    std::size_t i = 0;
    for (auto _ : state) {
        const auto& views = Shared().extra[i % kCategories];
        benchmark::DoNotOptimize(memory.Recognize(views[(i / kCategories) % views.size()]));
        ++i;
    }
}
BENCHMARK(BM_LibraryRecognize)->Unit(benchmark::kMillisecond);

// Open until ready to recognize: the file checks, the state and the caches (Refresh loads
// them; no instance's spin images are read).
void BM_LibraryOpen(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    for (auto _ : state) {
        Memory memory = Memory::Open(Shared().memory_path, Mode::kRead);
        benchmark::DoNotOptimize(memory.Refresh());
    }
}
BENCHMARK(BM_LibraryOpen)->Unit(benchmark::kMillisecond);

// Open until ready to change: also every instance's spin images, read and checked.
void BM_LibraryOpenWithSpinImages(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    for (auto _ : state) {
        Memory memory = Memory::Open(Shared().memory_path, Mode::kRead);
        benchmark::DoNotOptimize(&memory.agent());
    }
}
BENCHMARK(BM_LibraryOpenWithSpinImages)->Unit(benchmark::kMillisecond);

void OpenAndRecognize(benchmark::State& state, const std::filesystem::path& path) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    for (auto _ : state) {
        Memory memory = Memory::Open(path, Mode::kRead);
        benchmark::DoNotOptimize(memory.Recognize(Shared().extra[3][0]));
    }
}

void BM_LibraryOpenAndRecognize(benchmark::State& state) {
    OpenAndRecognize(state, Shared().memory_path);
}
BENCHMARK(BM_LibraryOpenAndRecognize)->Unit(benchmark::kMillisecond);

void BM_LibraryOpenAndRecognizeVersionOne(benchmark::State& state) {
    OpenAndRecognize(state, Shared().version_one_path);
}
BENCHMARK(BM_LibraryOpenAndRecognizeVersionOne)->Unit(benchmark::kMillisecond);

// One teach of one view into an existing category: one transaction, fsync included.
void BM_LibraryTeach(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    const auto path = CopyOfMemory("teach.oe3d");
    Memory memory = Memory::Open(path, Mode::kWrite);
    memory.agent();
    std::size_t i = 0;
    for (auto _ : state) {
        const int c = static_cast<int>(i % kCategories);
        memory.Teach(memory.Categories()[c].name, std::span(&Shared().extra[c][0], 1));
        ++i;
    }
    const auto info = memory.Info();
    state.counters["bytes_per_instance"] =
        static_cast<double>(info.file_bytes) / static_cast<double>(info.instances);
    state.counters["state_bytes"] = static_cast<double>(info.state_bytes);
    state.counters["caches_bytes"] = static_cast<double>(info.caches_bytes);
}
BENCHMARK(BM_LibraryTeach)->Unit(benchmark::kMillisecond)->Iterations(20);

// Runs the oe3d program (spawned directly, no shell) with its output to /dev/null; the exit code.
int RunCli(std::vector<std::string> args) {
    args.insert(args.begin(), OE3D_CLI_PATH);
    std::vector<char*> argv;
    for (auto& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (error != 0) return -1;
    int status = 0;
    if (waitpid(pid, &status, 0) != pid) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void CliRecognize(benchmark::State& state, const std::filesystem::path& path) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    for (auto _ : state) {
        if (RunCli({"recognize", path.string(), Shared().extra_paths[7]}) != 0) {
            return state.SkipWithError("oe3d failed");
        }
    }
}

// `oe3d recognize MEMORY VIEW`: process start-up, open, load, extract features, recognize.
void BM_CliRecognize(benchmark::State& state) { CliRecognize(state, Shared().memory_path); }
BENCHMARK(BM_CliRecognize)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CliRecognizeVersionOne(benchmark::State& state) {
    CliRecognize(state, Shared().version_one_path);
}
BENCHMARK(BM_CliRecognizeVersionOne)->Unit(benchmark::kMillisecond)->UseRealTime();

// `oe3d --version`: process start-up alone (the program, its libraries, the command table).
void BM_CliStartup(benchmark::State& state) {
    for (auto _ : state) {
        if (RunCli({"--version"}) != 0) return state.SkipWithError("oe3d failed");
    }
}
BENCHMARK(BM_CliStartup)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CliTeach(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    const auto path = CopyOfMemory("cli_teach.oe3d");
    for (auto _ : state) {
        if (RunCli({"teach", path.string(), "--category", "cup", Shared().extra_paths[9]}) != 0) {
            return state.SkipWithError("oe3d failed");
        }
    }
}
BENCHMARK(BM_CliTeach)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(10);

// `oe3d categories MEMORY`: start-up and the tables only (no agent load).
void BM_CliCategories(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    for (auto _ : state) {
        if (RunCli({"categories", Shared().memory_path.string()}) != 0) {
            return state.SkipWithError("oe3d failed");
        }
    }
}
BENCHMARK(BM_CliCategories)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
