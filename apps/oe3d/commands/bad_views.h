// --skip-bad-views for the commands that read a whole dataset (dataset info, evaluate
// crossval/open-ended): a view that cannot be read (a corrupt PCD, a crop with a malformed
// _loc.txt, a view too small for the pipeline, ...) stops the command with a one-line error that
// names the first bad view and counts the others, unless --skip-bad-views is given; then each
// bad view is reported on standard error ("oe3d: skipping <view>: <problem>"), recorded in the
// JSON output, and left out. Never silently.
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/io/dataset.h"

namespace oe3d::cli {

struct BadView {
    std::string view;   // relative to the dataset root
    std::string error;  // the one-line error
};

struct BadViewOptions {
    bool skip = false;
    void Add(CLI::App& app);
};

// Calls `load(i)` for every view of `dataset` (in parallel on `threads`, 0 = every core) and
// returns the views whose load threw an oe3d::Error, in dataset order. With !options.skip and
// at least one bad view, throws InvalidInput: "<first error> (N of M views cannot be read;
// --skip-bad-views leaves them out)". With options.skip, reports each on standard error.
std::vector<BadView> CheckViews(const io::Dataset& dataset, const BadViewOptions& options,
                                int threads, const std::function<void(std::size_t)>& load);

// The dataset without the bad views (io::WithoutViews).
io::Dataset WithoutBadViews(const io::Dataset& dataset, const std::vector<BadView>& bad);

// [{"view": ..., "error": ...}, ...]
nlohmann::json BadViewsJson(const std::vector<BadView>& bad);

// The features of every view of `dataset` through the cache (evaluation::LoadFeatures with
// evaluation::PipelineFeatures). When a view fails, every view is tried on its own to find all
// the bad ones (the good ones come from the cache the second time), then CheckViews' rules
// apply; `dataset`, `features` and `stats` then describe the views kept.
struct DatasetFeatures {
    io::Dataset dataset;
    std::vector<features::ViewFeatures> features;
    evaluation::CacheStats cache;
    std::vector<BadView> skipped;
};
DatasetFeatures LoadDatasetFeatures(io::Dataset dataset, const features::FeatureParams& params,
                                    const std::filesystem::path& cache_dir, int threads,
                                    const BadViewOptions& options);

}  // namespace oe3d::cli
