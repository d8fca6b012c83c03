// Our feature pipeline (ExtractFeatures) on real views, one thread and two, at the paper's
// settings (voxel 0.02 m, normal radius 0.05 m, spin image 8 / 0.09 m) and with a 0.015 m
// normal radius. Loading is outside the timing. Data: OE3D_DATA_DIR (../shared/data).
// BM_Stage/<stage>: each stage of the pipeline alone, one thread, on the recognition
// benchmark's target view (benchmarks/representation: restaurant20's 11th view of category 5)
// with the recommended preset's extraction (ESF 5,000 triplets, HSV 8x4x4 colour):
// kdtree, keypoints, normals (at the keypoints), spin_images (given those normals), colour,
// esf, and all (ExtractFeatures).
#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include <cmath>
#include <vector>

#include "oe3d/features/esf.h"
#include "oe3d/features/features.h"
#include "oe3d/features/normals.h"
#include "oe3d/features/point_index.h"
#include "oe3d/features/spin_image.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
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

// The recognition benchmark's target: the 11th view of category 5 in LoadDataset's order.
const oe3d::io::PointCloud* RecognitionTarget() {
    static const oe3d::io::PointCloud target = [] {
        const auto root = oe3d::testing::FindData("restaurant20");
        if (!root) return oe3d::io::PointCloud{};
        int seen = 0;
        for (const auto& view : oe3d::io::LoadDataset(*root).views) {
            if (view.category == 5 && seen++ == 10) return oe3d::io::LoadCloud(view.path);
        }
        return oe3d::io::PointCloud{};
    }();
    return target.empty() ? nullptr : &target;
}

void BM_Stage(benchmark::State& state, const std::string& stage) {
    const auto* cloud = RecognitionTarget();
    if (!cloud) {
        state.SkipWithError("data not found: restaurant20");
        return;
    }
    oe3d::features::FeatureParams params;  // the recommended preset's extraction
    params.esf = true;
    params.esf_samples = 5000;
    params.Set("colour_bins", "8x4x4");
    const std::span<const Eigen::Vector3f> points(cloud->points);
    const oe3d::features::PointIndex index(points);
    const auto keypoints =
        oe3d::features::VoxelKeypoints(points, index, params.voxel_size, params.keypoint_mode);
    const auto keypoint_normals = oe3d::features::EstimateNormals(
        points, index, keypoints, params.normal_radius, cloud->sensor_origin, 1);
    std::vector<Eigen::Vector3f> normals(points.size(), Eigen::Vector3f::Constant(NAN));
    for (std::size_t k = 0; k < keypoints.size(); ++k) normals[keypoints[k]] = keypoint_normals[k];
    const oe3d::features::SpinImageParams spin{params.image_width, params.support_length, 0.0f};
    for (auto _ : state) {
        if (stage == "kdtree") {
            const oe3d::features::PointIndex fresh(points);
            benchmark::DoNotOptimize(&fresh);
        } else if (stage == "keypoints") {
            benchmark::DoNotOptimize(oe3d::features::VoxelKeypoints(
                points, index, params.voxel_size, params.keypoint_mode));
        } else if (stage == "normals") {
            benchmark::DoNotOptimize(oe3d::features::EstimateNormals(
                points, index, keypoints, params.normal_radius, cloud->sensor_origin, 1));
        } else if (stage == "spin_images") {
            benchmark::DoNotOptimize(
                oe3d::features::SpinImages(points, normals, index, keypoints, spin, 1));
        } else if (stage == "colour") {
            benchmark::DoNotOptimize(oe3d::features::ColourHistogram(*cloud, params.colour));
        } else if (stage == "esf") {
            benchmark::DoNotOptimize(oe3d::features::Esf(
                *cloud, oe3d::features::EsfParams{params.esf_samples, 64, params.esf_seed}));
        } else {
            benchmark::DoNotOptimize(oe3d::features::ExtractFeatures(*cloud, params));
        }
    }
    state.counters["points"] = static_cast<double>(cloud->size());
    state.counters["keypoints"] = static_cast<double>(keypoints.size());
}
BENCHMARK_CAPTURE(BM_Stage, kdtree, "kdtree")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Stage, keypoints, "keypoints")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Stage, normals, "normals")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Stage, spin_images, "spin_images")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Stage, colour, "colour")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Stage, esf, "esf")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Stage, all, "all")->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
