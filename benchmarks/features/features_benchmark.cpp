// Our feature pipeline (ExtractFeatures) on real views, one thread and two, at the paper's
// settings (voxel 0.02 m, normal radius 0.05 m, spin image 8 / 0.09 m) and with a 0.015 m
// normal radius. Loading is outside the timing. Data: OE3D_DATA_DIR (../shared/data).
#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "test_data.h"

namespace {

const oe3d::io::PointCloud* View(const std::string& relative) {
    static std::map<std::string, oe3d::io::PointCloud> cache;
    if (auto it = cache.find(relative); it != cache.end()) return &it->second;
    const auto path = oe3d::testing::FindData(relative);
    if (!path) return nullptr;
    return &cache.emplace(relative, oe3d::io::LoadCloud(*path)).first->second;
}

void BM_ExtractFeatures(benchmark::State& state, const std::string& view, float normal_radius,
                        float support_angle_cos) {
    const auto* cloud = View(view);
    if (!cloud) {
        state.SkipWithError(("data not found: " + view).c_str());
        return;
    }
    oe3d::features::FeatureParams params;
    params.normal_radius = normal_radius;
    params.support_angle_cos = support_angle_cos;
    params.threads = static_cast<int>(state.range(0));
    std::size_t keypoints = 0;
    for (auto _ : state) {
        const auto features = oe3d::features::ExtractFeatures(*cloud, params);
        keypoints = static_cast<std::size_t>(features.keypoints.rows());
        benchmark::DoNotOptimize(features.spin_images.data());
    }
    state.counters["points"] = static_cast<double>(cloud->size());
    state.counters["keypoints"] = static_cast<double>(keypoints);
}

BENCHMARK_CAPTURE(BM_ExtractFeatures, milk_color, "fixtures/objects/milk_color.pcd", 0.05f, 0.0f)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ExtractFeatures, milk_color_nr015, "fixtures/objects/milk_color.pcd", 0.015f,
                  0.0f)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ExtractFeatures, milk_color_angle05, "fixtures/objects/milk_color.pcd", 0.05f,
                  0.5f)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ExtractFeatures, good_bottle, "fixtures/objects/good_bottle.pcd", 0.05f, 0.0f)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ExtractFeatures, r20_juice_0, "restaurant20/juice/juice_0.pcd", 0.05f, 0.0f)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
