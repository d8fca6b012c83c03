// Teach and recognize latency of a memory at 20 categories x 10 instances (real restaurant20
// views, the paper's default hybrid parameters), through the library and through the command
// line (process start-up included), and bytes on disk per instance.
//
//   build-memory/benchmarks/memory/oe3d_memory_benchmark
#include <benchmark/benchmark.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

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
    std::vector<std::vector<oe3d::features::ViewFeatures>> extra;  // per category, unseen views
    std::vector<std::string> extra_paths;
    bool ok = false;
};

oe3d::features::ViewFeatures Extract(const std::filesystem::path& path,
                                     const oe3d::features::FeatureParams& params) {
    return oe3d::features::ExtractFeatures(oe3d::io::LoadCloud(path), params);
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
        s->ok = true;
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

void BM_LibraryOpenAndRecognize(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    for (auto _ : state) {
        Memory memory = Memory::Open(Shared().memory_path, Mode::kRead);
        benchmark::DoNotOptimize(memory.Recognize(Shared().extra[3][0]));
    }
}
BENCHMARK(BM_LibraryOpenAndRecognize)->Unit(benchmark::kMillisecond);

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
}
BENCHMARK(BM_LibraryTeach)->Unit(benchmark::kMillisecond)->Iterations(20);

int RunCli(const std::string& args) {
    const std::string command = std::string(OE3D_CLI_PATH) + " " + args + " > /dev/null";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// `oe3d recognize MEMORY VIEW`: process start-up, open, load, extract features, recognize.
void BM_CliRecognize(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    const std::string args = Shared().memory_path.string() + " " + Shared().extra_paths[7];
    for (auto _ : state) {
        if (RunCli("recognize " + args) != 0) return state.SkipWithError("oe3d failed");
    }
}
BENCHMARK(BM_CliRecognize)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CliTeach(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    const auto path = CopyOfMemory("cli_teach.oe3d");
    for (auto _ : state) {
        if (RunCli("teach " + path.string() + " --category cup " + Shared().extra_paths[9]) != 0) {
            return state.SkipWithError("oe3d failed");
        }
    }
}
BENCHMARK(BM_CliTeach)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(10);

// `oe3d categories MEMORY`: start-up and the tables only (no agent load).
void BM_CliCategories(benchmark::State& state) {
    if (!Shared().ok) return state.SkipWithError("restaurant20 not found");
    for (auto _ : state) {
        if (RunCli("categories " + Shared().memory_path.string()) != 0) {
            return state.SkipWithError("oe3d failed");
        }
    }
}
BENCHMARK(BM_CliCategories)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
