// PCL 1.13's pipeline beside ours, in one process, on the same views: VoxelGrid + the nearest
// cloud point to each centroid (KdTreeFLANN), NormalEstimation over the whole cloud (PCL's
// spin images need a normal per input point) and SpinImageEstimation with the keypoints given
// as indices into the full cloud; ours is ExtractFeatures. PCL runs on one thread (its
// SpinImageEstimation has no parallel version) and, for "2", with NormalEstimationOMP on two.
// Each of our runs reports x_vs_pcl1 = (PCL one-thread time) / (our time), PCL's time being
// the best of three runs taken once per view. Loading is outside the timing.
#include <benchmark/benchmark.h>

#include <pcl/features/normal_3d.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/spin_image.h>
#include <pcl/filters/filter.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <tuple>

#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "test_data.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Loaded {
    oe3d::io::PointCloud ours;
    pcl::PointCloud<pcl::PointXYZ>::Ptr theirs;
};

const Loaded* View(const std::string& relative) {
    static std::map<std::string, Loaded> cache;
    if (auto it = cache.find(relative); it != cache.end()) return &it->second;
    const auto path = oe3d::testing::FindData(relative);
    if (!path) return nullptr;
    Loaded loaded{oe3d::io::LoadCloud(*path), std::make_shared<pcl::PointCloud<pcl::PointXYZ>>()};
    if (pcl::io::loadPCDFile(path->string(), *loaded.theirs) != 0) return nullptr;
    pcl::Indices kept;
    pcl::removeNaNFromPointCloud(*loaded.theirs, *loaded.theirs, kept);
    return &cache.emplace(relative, std::move(loaded)).first->second;
}

// The reference pipeline; returns the number of spin images.
std::size_t PclPipeline(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, double normal_radius,
                        int threads) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    grid.setLeafSize(0.02f, 0.02f, 0.02f);
    pcl::PointCloud<pcl::PointXYZ> centroids;
    grid.filter(centroids);
    pcl::KdTreeFLANN<pcl::PointXYZ> flann;
    flann.setInputCloud(cloud);
    auto keypoints = std::make_shared<pcl::Indices>();
    pcl::Indices nearest(1);
    std::vector<float> distances(1);
    for (const auto& c : centroids) {
        flann.nearestKSearch(c, 1, nearest, distances);
        keypoints->push_back(nearest[0]);
    }
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
    if (threads > 1) {
        pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation(
            static_cast<unsigned int>(threads));
        estimation.setInputCloud(cloud);
        estimation.setSearchMethod(tree);
        estimation.setRadiusSearch(normal_radius);
        estimation.compute(*normals);
    } else {
        pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
        estimation.setInputCloud(cloud);
        estimation.setSearchMethod(tree);
        estimation.setRadiusSearch(normal_radius);
        estimation.compute(*normals);
    }
    pcl::SpinImageEstimation<pcl::PointXYZ, pcl::Normal, pcl::Histogram<153>> spin(8, 0.0, 0);
    spin.setInputCloud(cloud);
    spin.setIndices(keypoints);
    spin.setInputNormals(normals);
    spin.setSearchMethod(tree);
    spin.setRadiusSearch(0.09);
    pcl::PointCloud<pcl::Histogram<153>> images;
    spin.compute(images);
    return images.size();
}

double PclSeconds(const std::string& view, const Loaded& loaded, double normal_radius) {
    static std::map<std::tuple<std::string, double>, double> cache;
    const auto key = std::make_tuple(view, normal_radius);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
    double best = 1e30;
    for (int run = 0; run < 3; ++run) {
        const auto start = Clock::now();
        benchmark::DoNotOptimize(PclPipeline(loaded.theirs, normal_radius, 1));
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
            PclPipeline(loaded->theirs, normal_radius, static_cast<int>(state.range(0))));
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
