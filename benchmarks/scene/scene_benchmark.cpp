// Segmentation (Euclidean and convex) plus recognition of a real 640x480 Kinect scene (mOSD
// learn33, five objects, one of them in two parts; the counter "objects" is what the
// segmenter returned) against an agent that knows 10 categories (restaurant20, 6 views each, the
// paper's hybrid method at its defaults).
//
//   build/benchmarks/oe3d_scene_benchmark   (OE3D_DATA_DIR overrides the data)
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "oe3d/io/cloud_file.h"
#include "oe3d/learning/agent.h"
#include "oe3d/scene/recognition.h"
#include "oe3d/scene/segmentation.h"
#include "test_data.h"

namespace {

using namespace oe3d;

struct Fixture {
    io::PointCloud scene;
    std::unique_ptr<learning::Agent> agent;
    bool ok = false;
};

const Fixture& Data() {
    static const Fixture fixture = [] {
        Fixture f;
        const auto scene = oe3d::testing::FindData("mosd_learn/learn33.pcd");
        const auto views = oe3d::testing::FindData("restaurant20");
        if (!scene || !views) return f;
        f.scene = io::LoadCloud(*scene);
        const char* categories[] = {"bowl", "cup",  "mug",   "cocacola", "juice",
                                    "milk", "fork", "knife", "plate",    "yogurt"};
        learning::AgentParams params;
        std::vector<std::vector<features::ViewFeatures>> taught;
        std::vector<FeatureMatrix> spins;
        Eigen::Index rows = 0;
        for (const char* category : categories) {
            taught.emplace_back();
            for (int i = 0; i < 6; ++i) {
                const auto path =
                    *views / category / (std::string(category) + "_" + std::to_string(i) + ".pcd");
                taught.back().push_back(
                    features::ExtractFeatures(io::LoadCloud(path), params.features));
                spins.push_back(taught.back().back().spin_images);
                rows += spins.back().rows();
            }
        }
        FeatureMatrix pool(rows, spins.front().cols());
        Eigen::Index row = 0;
        for (const auto& s : spins) {
            pool.middleRows(row, s.rows()) = s;
            row += s.rows();
        }
        f.agent = std::make_unique<learning::Agent>(params, pool);
        for (std::size_t c = 0; c < taught.size(); ++c) f.agent->Teach(categories[c], taught[c]);
        f.ok = true;
        return f;
    }();
    return fixture;
}

// Argument 0: the segmenter (0 euclidean, 1 convex).
scene::SegmentationParams Params(std::int64_t segmenter) {
    scene::SegmentationParams params;
    params.segmenter = segmenter == 0 ? scene::Segmenter::kEuclidean : scene::Segmenter::kConvex;
    return params;
}

void BM_Segment(benchmark::State& state) {
    const auto& data = Data();
    if (!data.ok) {
        state.SkipWithError("data not found (set OE3D_DATA_DIR)");
        return;
    }
    const auto params = Params(state.range(0));
    std::size_t objects = 0;
    for (auto _ : state) {
        auto segmentation = scene::SegmentTableTop(data.scene, params);
        benchmark::DoNotOptimize(segmentation.objects.data());
        objects = segmentation.objects.size();
    }
    state.counters["objects"] = static_cast<double>(objects);
    state.SetLabel(scene::SegmenterName(params.segmenter));
}
BENCHMARK(BM_Segment)
    ->ArgName("segmenter")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Segmentation, then the features and recognition of every object (scene::RecognizeObjects,
// threads = the second argument, over the objects).
void BM_SegmentAndRecognize(benchmark::State& state) {
    const auto& data = Data();
    if (!data.ok) {
        state.SkipWithError("data not found (set OE3D_DATA_DIR)");
        return;
    }
    const auto params = Params(state.range(0));
    const int threads = static_cast<int>(state.range(1));
    std::size_t objects = 0;
    for (auto _ : state) {
        const auto segmentation = scene::SegmentTableTop(data.scene, params);
        const auto answers = scene::RecognizeObjects(segmentation, *data.agent,
                                                     data.agent->params().Extraction(), threads);
        for (const auto& answer : answers) benchmark::DoNotOptimize(answer.recognition.distance);
        objects = answers.size();
    }
    state.counters["objects"] = static_cast<double>(objects);
    state.counters["categories"] = static_cast<double>(data.agent->Categories().size());
    state.SetLabel(scene::SegmenterName(params.segmenter));
}
BENCHMARK(BM_SegmentAndRecognize)
    ->ArgNames({"segmenter", "threads"})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
