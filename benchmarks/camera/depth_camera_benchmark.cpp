// Views of the virtual depth camera (camera/depth_camera.h): a geodesic sphere of 5,120
// triangles and 10 cm radius resting on the table, seen from 64 viewpoints drawn from the
// default range (elevation 15-75 degrees, 0.6-1.5 m), 640 x 480 Kinect intrinsics.
//   BM_Render/noise     one view per iteration, the default Kinect noise, colours
//   BM_Render/ideal     the same without noise
//   BM_Construct        DepthCamera's per-face set-up of the mesh
// Every thread renders from one shared DepthCamera, one view per call; views_per_second is the
// views of all threads over wall time (->Threads(2): both cores), points the mean per view.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "oe3d/camera/depth_camera.h"
#include "test_meshes.h"

namespace {

using namespace oe3d;

const io::TriangleMesh& Sphere() {
    static const io::TriangleMesh mesh = testing::IcoSphere({0.0f, 0.0f, 0.1f}, 0.1f, 4);
    return mesh;
}

const std::vector<camera::Viewpoint>& Viewpoints() {
    static const auto viewpoints = camera::SampleViewpoints({}, {0.0, 0.0, 0.1}, 64, 1);
    return viewpoints;
}

void BM_Render(benchmark::State& state, bool noise) {
    camera::RenderParams params;
    params.noise.enabled = noise;
    static std::unique_ptr<camera::DepthCamera> shared;
    if (state.thread_index() == 0) shared = std::make_unique<camera::DepthCamera>(Sphere(), params);
    // Thread 0 builds the camera before any thread's timing starts (the first KeepRunning
    // waits for every thread).
    std::size_t view = static_cast<std::size_t>(state.thread_index()) * 17;
    double points = 0.0;
    for (auto _ : state) {
        const auto& viewpoints = Viewpoints();
        const io::PointCloud cloud =
            shared->Render(viewpoints[view % viewpoints.size()], static_cast<std::uint64_t>(view));
        points += static_cast<double>(cloud.size());
        benchmark::DoNotOptimize(cloud.points.data());
        ++view;
    }
    state.counters["views_per_second"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["points"] = benchmark::Counter(points / static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kAvgThreads);
    state.counters["triangles"] = benchmark::Counter(static_cast<double>(Sphere().faces.size()),
                                                     benchmark::Counter::kAvgThreads);
}
BENCHMARK_CAPTURE(BM_Render, noise, true)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK_CAPTURE(BM_Render, ideal, false)->Threads(1)->Threads(2)->UseRealTime();

void BM_Construct(benchmark::State& state) {
    for (auto _ : state) {
        camera::DepthCamera built(Sphere(), camera::RenderParams{});
        benchmark::DoNotOptimize(built.triangles());
    }
}
BENCHMARK(BM_Construct);

}  // namespace

BENCHMARK_MAIN();
