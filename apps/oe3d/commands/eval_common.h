// Shared by the evaluation commands (evaluate, sweep): agent options, dataset and features.
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agent_options.h"
#include "bad_views.h"
#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/evaluation/feature_source.h"
#include "oe3d/evaluation/labelled_set.h"
#include "oe3d/learning/agent.h"

namespace oe3d::cli {

struct CacheOptions {
    std::string dir;  // empty = DefaultCacheDir()
    bool off = false;
    void Add(CLI::App& app);
    std::filesystem::path Resolve() const;  // empty path = no cache
};

// A dataset with its views' features: with a cache, read from it one view at a time
// (evaluation::CachedFeatureSource: the views' features are not held), without one, held.
struct EvaluationData {
    std::filesystem::path root;
    evaluation::LabelledSet set;
    std::shared_ptr<const std::vector<features::ViewFeatures>> held;  // without a cache
    std::unique_ptr<evaluation::FeatureSource> features;              // view v of set: Get(v)
    evaluation::CacheStats cache;
    double seconds = 0.0;
    std::vector<BadView> skipped;  // --skip-bad-views: the views left out (bad_views.h)
};

// Lists the dataset (io::LoadDataset) and makes every view's features through the cache (or, with
// no cache, computes and holds them); a view that cannot be read fails the command unless
// bad_views.skip (bad_views.h).
EvaluationData LoadEvaluationData(const std::filesystem::path& root,
                                  const features::FeatureParams& params,
                                  const std::filesystem::path& cache_dir, int threads,
                                  const BadViewOptions& bad_views = {});

// "a,b,c" -> {"a", "b", "c"}; every name must be a known method (InvalidArgument).
std::vector<std::string> ParseMethods(const std::string& single, const std::string& list);

}  // namespace oe3d::cli
