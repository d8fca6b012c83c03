// ESF (esf.h) on real views, one thread, at 5,000 / 10,000 / 20,000 triplets (PCL: 20,000).
// Loading is outside the timing. Data: OE3D_DATA_DIR (../shared/data).
#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include "oe3d/features/esf.h"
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

void BM_Esf(benchmark::State& state, const std::string& view) {
    const auto* cloud = View(view);
    if (!cloud) {
        state.SkipWithError(("data not found: " + view).c_str());
        return;
    }
    oe3d::features::EsfParams params;
    params.samples = static_cast<int>(state.range(0));
    for (auto _ : state) {
        const oe3d::Vector bins = oe3d::features::Esf(*cloud, params);
        benchmark::DoNotOptimize(bins.data());
    }
    state.counters["points"] = static_cast<double>(cloud->size());
}

#define OE3D_ESF(name, view)              \
    BENCHMARK_CAPTURE(BM_Esf, name, view) \
        ->Arg(5000)                       \
        ->Arg(10000)                      \
        ->Arg(20000)                      \
        ->Unit(benchmark::kMillisecond)

OE3D_ESF(milk_color, "fixtures/objects/milk_color.pcd");
OE3D_ESF(good_bottle, "fixtures/objects/good_bottle.pcd");
OE3D_ESF(r20_juice_0, "restaurant20/juice/juice_0.pcd");
OE3D_ESF(r20_plate_0, "restaurant20/plate/plate_0.pcd");

}  // namespace

BENCHMARK_MAIN();
