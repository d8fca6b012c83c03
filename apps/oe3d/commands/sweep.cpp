// oe3d sweep DATASET --grid GRID.json --out DIR [--shard i/N] [--jobs J]: cross-validation of
// every configuration of a grid (Table I), resumable and shardable (docs/evaluation.md).
// A configuration's keys are the agent's field names (voxel_size, specific_words, ...) and the
// protocol's: folds, split, pool_fraction and seed, the seed of every random choice (the folds,
// the pools and the method, as `oe3d evaluate --seed`). One progress line per configuration
// goes to standard error.
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>

#include "command.h"
#include "eval_common.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/evaluation/dataset_views.h"
#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/evaluation/results_json.h"
#include "oe3d/evaluation/sweep.h"
#include "oe3d/io/dataset.h"

namespace oe3d::cli {
namespace {

struct SweepOptions {
    std::string dataset, grid, out, shard = "0/1";
    int jobs = 1;
    int threads = 0;
    bool json = false;
    CacheOptions cache;
};

// Settings of a configuration that belong to the protocol, not to the agent.
bool IsProtocolKey(const std::string& key) {
    return key == "folds" || key == "seed" || key == "split" || key == "pool_fraction";
}

std::string Text(const nlohmann::json& value) {
    return value.is_string() ? value.get<std::string>() : value.dump();
}

// The features of the last few feature settings, shared by concurrent configurations.
class FeatureStore {
  public:
    FeatureStore(const evaluation::LabelledSet& set, std::filesystem::path cache, int threads)
        : set_(set), cache_(std::move(cache)), threads_(threads) {}

    std::shared_ptr<const std::vector<features::ViewFeatures>> Get(
        const features::FeatureParams& params) {
        std::lock_guard lock(mutex_);
        const auto key = params.Key();
        for (const auto& [k, value] : recent_) {
            if (k == key) return value;
        }
        auto loaded =
            std::make_shared<const std::vector<features::ViewFeatures>>(evaluation::LoadFeatures(
                set_.files, params, cache_, threads_, evaluation::PipelineFeatures(params)));
        recent_.emplace_back(key, loaded);
        if (recent_.size() > 2) recent_.pop_front();
        return loaded;
    }

  private:
    const evaluation::LabelledSet& set_;
    std::filesystem::path cache_;
    int threads_;
    std::mutex mutex_;
    std::deque<std::pair<std::string, std::shared_ptr<const std::vector<features::ViewFeatures>>>>
        recent_;
};

int RunSweepCommand(const SweepOptions& o) {
    const auto grid = evaluation::ParseGrid(
        [&] {
            const auto bytes = evaluation::ReadFileBytes(o.grid);
            return std::string(bytes.begin(), bytes.end());
        }(),
        o.grid);
    const auto shard = evaluation::ParseShard(o.shard);
    if (o.jobs < 0) throw InvalidArgument("--jobs must be >= 0");
    // Check every configuration's parameters before running any.
    for (std::size_t k = 0; k < grid.size(); ++k) {
        if (!shard.Has(k)) continue;
        learning::AgentParams params;
        std::vector<std::string> given;
        const auto config = evaluation::GridConfig(grid, k);
        for (auto it = config.begin(); it != config.end(); ++it) {
            if (!IsProtocolKey(it.key())) {
                params.Set(it.key(), Text(it.value()));
                if (it.key() != "method") given.push_back(it.key());
            } else if (it.key() == "seed") {
                params.Set("seed", Text(it.value()));
            }
        }
        params.Validate();
        params.RejectIgnored(given);
    }
    const auto set = evaluation::FromDataset(io::LoadDataset(o.dataset));
    const int jobs = ResolveThreads(o.jobs);
    FeatureStore store(set, o.cache.Resolve(), o.threads);
    const auto stats = evaluation::RunSweep(
        grid, o.out, shard, jobs,
        [&](const nlohmann::json& config) {
            learning::AgentParams params;
            evaluation::CrossValParams cv;
            cv.threads = jobs > 1 ? 1 : o.threads;
            for (auto it = config.begin(); it != config.end(); ++it) {
                const auto& key = it.key();
                if (key == "folds") {
                    cv.folds = it.value().get<int>();
                } else if (key == "seed") {
                    // The study's seed: the folds, the pools and the method.
                    cv.seed = it.value().get<std::uint64_t>();
                    params.method.seed = cv.seed;
                } else if (key == "split") {
                    cv.split = evaluation::ParseSplitKind(Text(it.value()));
                } else if (key == "pool_fraction") {
                    cv.pool_fraction = it.value().get<double>();
                } else {
                    params.Set(key, Text(it.value()));
                }
            }
            const auto features = store.Get(params.Extraction());
            auto result = evaluation::ToJson(evaluation::CrossValidate(set, *features, params, cv));
            result.erase("fold_of_view");  // the same for every configuration of one seed
            result["dataset"] = o.dataset;
            return result;
        },
        ProgressLines("sweep " + o.out));
    if (o.json) {
        nlohmann::json failures = nlohmann::json::array();
        for (const auto& f : stats.failures) {
            failures.push_back({{"index", f.index}, {"hash", f.hash}, {"error", f.error}});
        }
        std::printf("%s\n", nlohmann::json({{"out", o.out},
                                            {"shard", o.shard},
                                            {"in_shard", stats.in_shard},
                                            {"skipped", stats.skipped},
                                            {"evaluated", stats.evaluated},
                                            {"failed", stats.failed},
                                            {"failures", failures}})
                                .dump(2)
                                .c_str());
    } else {
        std::printf(
            "sweep %s: %zu configurations in shard %s, %zu already done, %zu evaluated, %zu "
            "failed\n",
            o.out.c_str(), stats.in_shard, o.shard.c_str(), stats.skipped, stats.evaluated,
            stats.failed);
    }
    for (const auto& f : stats.failures) {
        std::fprintf(stderr, "oe3d: sweep %s: configuration %zu (%s) failed: %s\n", o.out.c_str(),
                     f.index, f.hash.c_str(), f.error.c_str());
    }
    // Non-zero when any configuration failed (each is recorded in DIR/<hash>.failed.json and
    // evaluated again when the same command is run again).
    return stats.failed > 0 ? 1 : 0;
}

std::function<int()> SetupSweep(CLI::App& app) {
    auto o = std::make_shared<SweepOptions>();
    app.add_option("DATASET", o->dataset, "dataset folder")->required();
    app.add_option("--grid", o->grid, "grid JSON (experiments/grids/*.json)")->required();
    app.add_option("--out", o->out, "folder of per-configuration results")->required();
    app.add_option("--shard", o->shard, "i/N: run configurations k with k % N == i")
        ->capture_default_str();
    app.add_option("--jobs", o->jobs, "configurations at once (0 = every core)")
        ->capture_default_str();
    app.add_option("--threads", o->threads,
                   "threads for features and folds (0 = every core; 1 with --jobs > 1)")
        ->capture_default_str();
    app.add_flag("--json", o->json, "print what was run as JSON on stdout");
    o->cache.Add(app);
    SetExample(app,
               "oe3d sweep restaurant20 --grid experiments/grids/paper_table1.json --out sweep/ "
               "--shard 0/11 --jobs 2 --threads 1");
    return [o]() { return RunSweepCommand(*o); };
}

}  // namespace

OE3D_COMMAND("sweep", "cross-validation of every configuration of a parameter grid (Table I)",
             SetupSweep);

}  // namespace oe3d::cli
