// Reading Washington RGB-D cropped views (io::LoadWrgbdCrop): PNG decoding (libpng), the loc
// file and back-projection, one thread.
//   BM_Crop150/file    a 150 x 150 crop view from files (three files read, decoded, projected)
//   BM_Crop150/memory  the same view already in memory (ParseWrgbdCrop: decoding + projection)
//   BM_Crop150/*_2_threads  the same with decode_threads = 2 (wall time)
//   BM_FixtureView     each real view of fixtures/wrgbd_crops, from files
// The 150 x 150 view is cut from a real Kinect frame (fixtures/scenes/
// milk_cartoon_all_small_clorox.pcd, organized 640 x 480): its depth in millimetres as a 16-bit
// PNG and its colours as an RGB PNG, the window at (245, 165) in the frame, written to a
// temporary folder with libpng's default compression. Data: OE3D_DATA_DIR (../shared/data).
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include "oe3d/io/cloud_file.h"
#include "oe3d/io/pcd.h"
#include "oe3d/io/wrgbd_crop.h"
#include "png_writer.h"
#include "test_data.h"

namespace {

namespace fs = std::filesystem;
constexpr int kSide = 150, kLeft = 245, kTop = 165;

std::vector<std::uint8_t> ReadAll(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The 150 x 150 crop view, written once; nullptr when the scene is not there.
const oe3d::io::WrgbdCropFiles* Crop150() {
    static std::unique_ptr<oe3d::testing::TempDir> dir;
    static oe3d::io::WrgbdCropFiles files;
    if (dir) return &files;
    const auto scene = oe3d::testing::FindData("fixtures/scenes/milk_cartoon_all_small_clorox.pcd");
    if (!scene) return nullptr;
    const oe3d::io::PointCloud cloud = oe3d::io::LoadPcd(*scene);
    std::vector<std::uint16_t> depth(kSide * kSide, 0), colour(kSide * kSide * 3, 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const int u = cloud.pixel[i] % cloud.width - kLeft, v = cloud.pixel[i] / cloud.width - kTop;
        if (u < 0 || v < 0 || u >= kSide || v >= kSide) continue;
        const auto p = static_cast<std::size_t>(v * kSide + u);
        depth[p] = static_cast<std::uint16_t>(std::lround(cloud.points[i].z() * 1000.0f));
        for (int c = 0; c < 3; ++c) colour[3 * p + c] = cloud.colours[i][c];
    }
    dir = std::make_unique<oe3d::testing::TempDir>();
    files = oe3d::io::WrgbdCropFilesOf(*dir / "scene_1_1_1_depthcrop.png");
    oe3d::testing::WritePng(files.depth, kSide, kSide, 1, 16, depth);
    oe3d::testing::WritePng(files.colour, kSide, kSide, 3, 8, colour);
    std::ofstream(files.loc) << kLeft << "," << kTop;
    return &files;
}

void BM_Crop150(benchmark::State& state, bool from_files, int decode_threads) {
    const auto* files = Crop150();
    if (!files) {
        state.SkipWithError("data not found: fixtures/scenes/milk_cartoon_all_small_clorox.pcd");
        return;
    }
    const auto depth = ReadAll(files->depth), colour = ReadAll(files->colour),
               loc = ReadAll(files->loc);
    const oe3d::io::WrgbdCropBytes bytes{depth, colour, loc, std::nullopt, *files};
    oe3d::io::WrgbdCropParams params;
    params.decode_threads = decode_threads;
    std::size_t points = 0;
    for (auto _ : state) {
        const auto cloud = from_files ? oe3d::io::LoadWrgbdCrop(files->depth, params)
                                      : oe3d::io::ParseWrgbdCrop(bytes, params);
        points = cloud.size();
        benchmark::DoNotOptimize(cloud.points.data());
    }
    state.counters["points"] = static_cast<double>(points);
    state.counters["pixels"] = kSide * kSide;
    state.counters["png_bytes"] = static_cast<double>(depth.size() + colour.size());
}
BENCHMARK_CAPTURE(BM_Crop150, file, true, 1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Crop150, memory, false, 1)->Unit(benchmark::kMicrosecond);
// The colour crop decoded on a second thread (WrgbdCropParams::decode_threads = 2): wall time.
BENCHMARK_CAPTURE(BM_Crop150, file_2_threads, true, 2)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Crop150, memory_2_threads, false, 2)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

void BM_FixtureView(benchmark::State& state, const std::string& relative) {
    const auto path = oe3d::testing::FindData("fixtures/wrgbd_crops/" + relative);
    if (!path) {
        state.SkipWithError(("data not found: fixtures/wrgbd_crops/" + relative).c_str());
        return;
    }
    std::size_t points = 0;
    for (auto _ : state) {
        const auto cloud = oe3d::io::LoadCloud(*path);
        points = cloud.size();
        benchmark::DoNotOptimize(cloud.points.data());
    }
    state.counters["points"] = static_cast<double>(points);
}
BENCHMARK_CAPTURE(BM_FixtureView, ball_1_60x57, "ball/ball_1/ball_1_1_2_depthcrop.png")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_FixtureView, spray_1_69x140, "spray/spray_1/spray_1_1_2_depthcrop.png")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_FixtureView, water_bottle_2_72x175,
                  "water_bottle/water_bottle_2/water_bottle_2_1_1_depthcrop.png")
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
