// Parameter sweeps (Kasaei 2019, Table I: 900 configurations of VS, IW, SL, V, K and V^c).
//
// A grid file is a JSON object:
//   {"fixed": {"method": "hybrid", "folds": 10, "seed": 1, "split": "view"},
//    "grid":  {"voxel_size": [0.02, 0.04], "image_width": [4, 8], ...}}
// Its configurations are the cartesian product of the "grid" lists (in the file's order, the
// last parameter varying fastest), each merged with "fixed". A configuration is identified by
// ConfigHash (the hash of its canonical JSON, keys sorted) and written, when finished, to
// DIR/<hash>.json atomically; a sweep skips every configuration whose file is present and
// readable, so an interrupted sweep resumes where it stopped; a configuration that failed is
// recorded in DIR/<hash>.failed.json and evaluated again on resuming. --shard i/N keeps
// configuration k (0-based, in product order) when k % N == i, so N machines split one grid.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "oe3d/evaluation/progress.h"

namespace oe3d::evaluation {

struct Grid {
    nlohmann::json fixed = nlohmann::json::object();
    // Parameter name -> its values, in the file's order.
    std::vector<std::pair<std::string, std::vector<nlohmann::json>>> axes;

    std::size_t size() const;  // number of configurations
};

// FormatError naming `what` when the JSON does not have the shape above (an axis without
// values, a parameter both fixed and swept, a value that is neither number nor string).
Grid ParseGrid(std::string_view text, const std::string& what);

// Configuration `index` (0 <= index < grid.size()): fixed + one value per axis.
nlohmann::json GridConfig(const Grid& grid, std::size_t index);

// 16 hex digits of the hash of config.dump() (nlohmann's objects keep keys sorted).
std::string ConfigHash(const nlohmann::json& config);

struct Shard {
    int index = 0;  // 0-based
    int count = 1;
    bool Has(std::size_t config) const {
        return config % static_cast<std::size_t>(count) == static_cast<std::size_t>(index);
    }
};
// "i/N" with 0 <= i < N; InvalidArgument else.
Shard ParseShard(std::string_view text);

// Evaluates one configuration; returns its result (written under "result").
using EvaluateConfig = std::function<nlohmann::json(const nlohmann::json& config)>;

// A failed configuration's record: DIR/<hash>.failed.json = {"config", "hash", "index",
// "error"}. It is not a finished file, so a resumed sweep evaluates the configuration again
// (and removes the record when it succeeds).
inline constexpr std::string_view kFailedSuffix = ".failed.json";

struct SweepFailure {
    std::size_t index = 0;  // grid index
    std::string hash;
    std::string error;  // the exception's message
};

struct SweepStats {
    // evaluated = finished now; failed = threw (recorded in DIR/<hash>.failed.json).
    std::size_t in_shard = 0, skipped = 0, evaluated = 0, failed = 0;
    std::vector<SweepFailure> failures;  // in grid order
};

// k-means results RunSweep remembers while it runs (dictionary::KMeansMemoScope): about one
// feature setting's folds x V shared dictionaries and folds x categories x V^c category
// dictionaries of restaurant20 at the paper's sizes (60 KB each).
inline constexpr std::size_t kSweepKMeansMemoBytes = std::size_t{160} << 20;

// Runs every configuration of `shard` not yet in `out_dir`, `jobs` at a time (0 = every core),
// writing DIR/<hash>.json = {"config", "hash", "index", "result"}. A configuration whose
// `evaluate` throws (any std::exception) is recorded in DIR/<hash>.failed.json and listed in
// the stats; the others go on. `progress` is called once per configuration (unit
// "configuration", index = its grid index, total = the configurations left to evaluate,
// score = the result's /accuracy/mean when it has one; a failed one has its error set).
SweepStats RunSweep(const Grid& grid, const std::filesystem::path& out_dir, Shard shard, int jobs,
                    const EvaluateConfig& evaluate, const ProgressCallback& progress = {});

// Table I from a sweep folder: for each parameter whose value varies among the finished
// configurations, the mean of `metric` (a JSON pointer into each result, e.g.
// "/accuracy/mean") per value; the best configuration; and the failed ones. InvalidInput when
// no configuration finished.
struct SweepSummary {
    struct Value {
        nlohmann::json value;
        double mean = 0.0;
        std::size_t configs = 0;
    };
    std::vector<std::pair<std::string, std::vector<Value>>> parameters;
    std::size_t configs = 0;
    nlohmann::json best_config;
    double best = 0.0;
    // Configurations with a failed record and no finished file (sorted by hash).
    struct Failure {
        std::string hash;
        nlohmann::json config;  // null when the record is unreadable
        std::string error;
    };
    std::vector<Failure> failures;
};
SweepSummary SummarizeSweep(const std::filesystem::path& out_dir, const std::string& metric);

}  // namespace oe3d::evaluation
