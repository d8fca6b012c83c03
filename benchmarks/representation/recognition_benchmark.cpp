// One recognition per method with 20 categories of 10 stored instances each (restaurant20),
// on one core: BM_Recognize/<method> includes the features of the target view (load excluded),
// BM_RecognizeOnly/<method> is the recognition alone. <method>+channels is the method with the
// recommended preset's ESF and colour channels (learning/presets.h: their weights, HSV 8x4x4),
// and preset:recommended the recommended configuration itself. Every agent's views (stored and
// target) are extracted with its own AgentParams::Extraction(). The stored instances'
// representations are up to date before timing (a first Recognize does the lazy recomputation).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/learning/agent.h"
#include "oe3d/learning/presets.h"
#include "test_data.h"

namespace {

using Taught = std::vector<std::vector<oe3d::features::ViewFeatures>>;  // [category][10]

struct Setup {
    std::vector<std::vector<oe3d::io::PointCloud>> clouds;  // [category][10]
    Taught taught;  // with ESF, default colour (what the methods alone extract, and more)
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
        s.clouds.resize(dataset.categories.size());
        s.taught.resize(dataset.categories.size());
        for (const auto& view : dataset.views) {
            auto& taught = s.taught[view.category];
            if (taught.size() < 10) {
                // With ESF, which the esf method reads (the others ignore it).
                auto with_esf = s.params.features;
                with_esf.esf = true;
                s.clouds[view.category].push_back(oe3d::io::LoadCloud(view.path));
                taught.push_back(
                    oe3d::features::ExtractFeatures(s.clouds[view.category].back(), with_esf));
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

// The stored views extracted with `extraction` (the setup's when it extracts what they need).
const Taught& TaughtWith(const oe3d::features::FeatureParams& extraction) {
    const Setup& s = GetSetup();
    auto with_esf = s.params.features;
    with_esf.esf = true;
    if (extraction.Key() == with_esf.Key() || extraction.Key() == s.params.features.Key()) {
        return s.taught;
    }
    static std::mutex lock;
    static std::map<std::string, Taught> by_key;
    std::lock_guard guard(lock);
    auto [it, fresh] = by_key.try_emplace(extraction.Key());
    if (fresh) {
        for (const auto& clouds : s.clouds) {
            auto& category = it->second.emplace_back();
            for (const auto& cloud : clouds) {
                category.push_back(oe3d::features::ExtractFeatures(cloud, extraction));
            }
        }
    }
    return it->second;
}

// `method` at the defaults, or with the recommended preset's ESF and colour channels, or
// (method "preset:recommended") the preset itself.
oe3d::learning::AgentParams Params(const std::string& method, bool channels) {
    const std::string preset = "preset:";
    if (method.rfind(preset, 0) == 0) {
        return oe3d::learning::ApplyPreset(method.substr(preset.size()), GetSetup().params);
    }
    auto params = GetSetup().params;
    if (channels) {
        const auto recommended = oe3d::learning::ApplyPreset("recommended", params);
        params.esf_weight = recommended.esf_weight;
        params.colour_weight = recommended.colour_weight;
        params.features = recommended.features;
    }
    params.method.method = method;
    return params;
}

std::unique_ptr<oe3d::learning::Agent> MakeTaught(const oe3d::learning::AgentParams& params) {
    const Setup& s = GetSetup();
    const Taught& taught = TaughtWith(params.Extraction());
    auto agent = std::make_unique<oe3d::learning::Agent>(params, s.pool);
    for (std::size_t c = 0; c < s.names.size(); ++c) agent->Teach(s.names[c], taught[c]);
    return agent;
}

void BM_Recognize(benchmark::State& state, const std::string& method, bool channels,
                  bool with_features) {
    const Setup& s = GetSetup();
    if (!s.ok) {
        state.SkipWithError("restaurant20 not found (set OE3D_DATA_DIR)");
        return;
    }
    const auto agent = MakeTaught(Params(method, channels));
    // What this agent extracts (ESF for the esf method and the ESF channel).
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
    auto add = [](const std::string& name, const std::string& method, bool channels) {
        benchmark::RegisterBenchmark(("BM_Recognize/" + name).c_str(), BM_Recognize, method,
                                     channels, true)
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("BM_RecognizeOnly/" + name).c_str(), BM_Recognize, method,
                                     channels, false)
            ->Unit(benchmark::kMillisecond);
    };
    for (const auto& method : oe3d::representation::MethodNames()) add(method, method, false);
    for (const auto& method : oe3d::representation::MethodNames()) {
        add(method + "+channels", method, true);
    }
    add("preset:recommended", "preset:recommended", false);
    return true;
}();

}  // namespace

BENCHMARK_MAIN();
