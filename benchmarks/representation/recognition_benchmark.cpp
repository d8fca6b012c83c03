// One recognition per method with 20 categories of 10 stored instances each (restaurant20),
// on one core: BM_Recognize/<method> includes the features of the target view (load excluded),
// BM_RecognizeOnly/<method> is the recognition alone. The stored instances' representations
// are up to date before timing (a first Recognize does the lazy recomputation).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/learning/agent.h"
#include "test_data.h"

namespace {

struct Setup {
    std::vector<std::vector<oe3d::features::ViewFeatures>> taught;  // [category][10]
    std::vector<std::string> names;
    oe3d::FeatureMatrix pool;
    oe3d::io::PointCloud target;
    oe3d::learning::AgentParams params;
    bool ok = false;
};

const Setup& GetSetup() {
    static const Setup setup = [] {
        Setup s;
        const auto root = oe3d::testing::FindData("restaurant20");
        if (!root) return s;
        const auto dataset = oe3d::io::LoadDataset(*root);
        s.names = dataset.categories;
        s.taught.resize(dataset.categories.size());
        std::vector<const oe3d::features::ViewFeatures*> all;
        for (const auto& view : dataset.views) {
            auto& taught = s.taught[view.category];
            if (taught.size() < 10) {
                // With ESF, which the esf method reads (the others ignore it).
                auto with_esf = s.params.features;
                with_esf.esf = true;
                taught.push_back(
                    oe3d::features::ExtractFeatures(oe3d::io::LoadCloud(view.path), with_esf));
            } else if (s.target.empty() && view.category == 5) {
                s.target = oe3d::io::LoadCloud(view.path);
            }
        }
        std::vector<oe3d::features::ViewFeatures> pool_views;
        for (const auto& category : s.taught) {
            pool_views.insert(pool_views.end(), category.begin(), category.end());
        }
        s.pool = oe3d::representation::StackPool(pool_views);
        s.ok = true;
        return s;
    }();
    return setup;
}

std::unique_ptr<oe3d::learning::Agent> Taught(const std::string& method) {
    const Setup& s = GetSetup();
    auto params = s.params;
    params.method.method = method;
    auto agent = std::make_unique<oe3d::learning::Agent>(params, s.pool);
    for (std::size_t c = 0; c < s.names.size(); ++c) agent->Teach(s.names[c], s.taught[c]);
    return agent;
}

void BM_Recognize(benchmark::State& state, const std::string& method, bool with_features) {
    const Setup& s = GetSetup();
    if (!s.ok) {
        state.SkipWithError("restaurant20 not found (set OE3D_DATA_DIR)");
        return;
    }
    const auto agent = Taught(method);
    // What this method's agent extracts (ESF only for the esf method).
    const auto extraction = agent->params().Extraction();
    const auto features = oe3d::features::ExtractFeatures(s.target, extraction);
    benchmark::DoNotOptimize(agent->Recognize(features));  // the lazy recomputation
    for (auto _ : state) {
        if (with_features) {
            const auto view = oe3d::features::ExtractFeatures(s.target, extraction);
            benchmark::DoNotOptimize(agent->Recognize(view));
        } else {
            benchmark::DoNotOptimize(agent->Recognize(features));
        }
    }
    state.counters["keypoints"] = static_cast<double>(features.spin_images.rows());
}

const bool kRegistered = [] {
    for (const auto& method : oe3d::representation::MethodNames()) {
        benchmark::RegisterBenchmark(("BM_Recognize/" + method).c_str(), BM_Recognize, method, true)
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("BM_RecognizeOnly/" + method).c_str(), BM_Recognize, method,
                                     false)
            ->Unit(benchmark::kMillisecond);
    }
    return true;
}();

}  // namespace

BENCHMARK_MAIN();
