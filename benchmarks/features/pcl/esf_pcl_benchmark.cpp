// PCL 1.13's pcl::ESFEstimation beside our Esf (esf.h), one thread, 20,000 triplets (PCL's
// fixed count), in one process, on the same views; loading is outside the timing. PCL's
// estimator is built once per view (its 64^3 table is allocated in the constructor, not
// timed). Each of our runs reports x_vs_pcl = PCL's CPU time per call (the best of five calls,
// taken once per view) / ours, both the CPU time of this thread.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <map>
#include <memory>
#include <string>

#include "oe3d/features/esf.h"
#include "oe3d/io/cloud_file.h"
#include "pcl_esf_reference.h"
#include "test_data.h"

namespace {

using oe3d::features::pcl_reference::PclEsf;

double ThreadSeconds() {
    timespec now{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

struct Loaded {
    oe3d::io::PointCloud ours;
    std::unique_ptr<PclEsf> theirs;
    double pcl_seconds = 0.0;  // best of five
};

const Loaded* View(const std::string& relative) {
    static std::map<std::string, Loaded> cache;
    if (auto it = cache.find(relative); it != cache.end()) return &it->second;
    const auto path = oe3d::testing::FindData(relative);
    if (!path) return nullptr;
    Loaded loaded;
    loaded.ours = oe3d::io::LoadCloud(*path);
    std::vector<float> xyz;
    for (const auto& p : loaded.ours.points) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
    loaded.theirs = std::make_unique<PclEsf>(xyz);
    loaded.pcl_seconds = 1e30;
    for (int run = 0; run < 5; ++run) {
        const double start = ThreadSeconds();
        benchmark::DoNotOptimize(loaded.theirs->Compute().data());
        loaded.pcl_seconds = std::min(loaded.pcl_seconds, ThreadSeconds() - start);
    }
    return &cache.emplace(relative, std::move(loaded)).first->second;
}

void BM_PclEsf(benchmark::State& state, const std::string& view) {
    const auto* loaded = View(view);
    if (!loaded) {
        state.SkipWithError(("data not found: " + view).c_str());
        return;
    }
    for (auto _ : state) benchmark::DoNotOptimize(loaded->theirs->Compute().data());
    state.counters["points"] = static_cast<double>(loaded->ours.size());
}

void BM_OursEsf(benchmark::State& state, const std::string& view) {
    const auto* loaded = View(view);
    if (!loaded) {
        state.SkipWithError(("data not found: " + view).c_str());
        return;
    }
    const oe3d::features::EsfParams params;  // 20,000 triplets, 64^3
    double seconds = 0.0;
    for (auto _ : state) {
        const double start = ThreadSeconds();
        const oe3d::Vector bins = oe3d::features::Esf(loaded->ours, params);
        seconds += ThreadSeconds() - start;
        benchmark::DoNotOptimize(bins.data());
    }
    const double ours = seconds / static_cast<double>(state.iterations());
    state.counters["pcl_cpu_ms"] = loaded->pcl_seconds * 1e3;
    state.counters["x_vs_pcl"] = loaded->pcl_seconds / ours;
}

#define OE3D_ESF_PAIR(name, view)                                            \
    BENCHMARK_CAPTURE(BM_PclEsf, name, view)->Unit(benchmark::kMillisecond); \
    BENCHMARK_CAPTURE(BM_OursEsf, name, view)->Unit(benchmark::kMillisecond)

OE3D_ESF_PAIR(milk_color, "fixtures/objects/milk_color.pcd");
OE3D_ESF_PAIR(good_bottle, "fixtures/objects/good_bottle.pcd");
OE3D_ESF_PAIR(r20_juice_0, "restaurant20/juice/juice_0.pcd");
OE3D_ESF_PAIR(r20_plate_0, "restaurant20/plate/plate_0.pcd");

}  // namespace

BENCHMARK_MAIN();
