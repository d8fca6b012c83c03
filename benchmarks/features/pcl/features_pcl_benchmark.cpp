// PCL 1.13's pipeline beside ours, in one process, on the same views: VoxelGrid + the nearest
// cloud point to each centroid (KdTreeFLANN), NormalEstimation over the whole cloud (PCL's
// spin images need a normal per input point) and SpinImageEstimation with the keypoints given
// as indices into the full cloud; ours is ExtractFeatures. PCL runs on one thread (its
// SpinImageEstimation has no parallel version) and, for "2", with NormalEstimationOMP on two.
// Each of our runs reports x_vs_pcl1 = (PCL one-thread time) / (our time), PCL's time being
// the best of three runs taken once per view. Loading is outside the timing.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "pcl_reference.h"
#include "test_data.h"

namespace {

using Clock = std::chrono::steady_clock;
using oe3d::features::pcl_reference::Reference;

struct Loaded {
    oe3d::io::PointCloud ours;
    std::unique_ptr<Reference> theirs;
};

const Loaded* View(const std::string& relative) {
    static std::map<std::string, Loaded> cache;
    if (auto it = cache.find(relative); it != cache.end()) return &it->second;
    const auto path = oe3d::testing::FindData(relative);
    if (!path) return nullptr;
    Loaded loaded{oe3d::io::LoadCloud(*path), std::make_unique<Reference>(path->string())};
    return &cache.emplace(relative, std::move(loaded)).first->second;
}

std::size_t PclPipeline(const Reference& reference, double normal_radius, int threads) {
    return reference.Pipeline(0.02f, normal_radius, 0.09f, threads);
}

double PclSeconds(const std::string& view, const Loaded& loaded, double normal_radius) {
    static std::map<std::tuple<std::string, double>, double> cache;
    const auto key = std::make_tuple(view, normal_radius);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
    double best = 1e30;
    for (int run = 0; run < 3; ++run) {
        const auto start = Clock::now();
        benchmark::DoNotOptimize(PclPipeline(*loaded.theirs, normal_radius, 1));
        best = std::min(best, std::chrono::duration<double>(Clock::now() - start).count());
    }
    return cache[key] = best;
}

void BM_Pcl(benchmark::State& state, const std::string& view, double normal_radius) {
    const auto* loaded = View(view);
    if (!loaded) {
        state.SkipWithError(("data not found: " + view).c_str());
        return;
    }
    for (auto _ : state) {
        benchmark::DoNotOptimize(
            PclPipeline(*loaded->theirs, normal_radius, static_cast<int>(state.range(0))));
    }
    state.counters["points"] = static_cast<double>(loaded->ours.size());
}

void BM_Ours(benchmark::State& state, const std::string& view, double normal_radius) {
    const auto* loaded = View(view);
    if (!loaded) {
        state.SkipWithError(("data not found: " + view).c_str());
        return;
    }
    const double pcl_seconds = PclSeconds(view, *loaded, normal_radius);
    oe3d::features::FeatureParams params;
    params.normal_radius = static_cast<float>(normal_radius);
    params.threads = static_cast<int>(state.range(0));
    double seconds = 0.0;
    for (auto _ : state) {
        const auto start = Clock::now();
        const auto features = oe3d::features::ExtractFeatures(loaded->ours, params);
        seconds += std::chrono::duration<double>(Clock::now() - start).count();
        benchmark::DoNotOptimize(features.spin_images.data());
    }
    const double ours = seconds / static_cast<double>(state.iterations());
    state.counters["pcl1_ms"] = pcl_seconds * 1e3;
    state.counters["x_vs_pcl1"] = pcl_seconds / ours;
}

#define OE3D_PCL_PAIR(name, view, radius)          \
    BENCHMARK_CAPTURE(BM_Pcl, name, view, radius)  \
        ->Arg(1)                                   \
        ->Arg(2)                                   \
        ->Unit(benchmark::kMillisecond)            \
        ->UseRealTime();                           \
    BENCHMARK_CAPTURE(BM_Ours, name, view, radius) \
        ->Arg(1)                                   \
        ->Arg(2)                                   \
        ->Unit(benchmark::kMillisecond)            \
        ->UseRealTime()

OE3D_PCL_PAIR(milk_color, "fixtures/objects/milk_color.pcd", 0.05);
OE3D_PCL_PAIR(milk_color_nr015, "fixtures/objects/milk_color.pcd", 0.015);
OE3D_PCL_PAIR(good_bottle, "fixtures/objects/good_bottle.pcd", 0.05);
OE3D_PCL_PAIR(r20_juice_0, "restaurant20/juice/juice_0.pcd", 0.05);

}  // namespace

BENCHMARK_MAIN();
