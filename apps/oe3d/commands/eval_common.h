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
#include "oe3d/evaluation/labelled_set.h"
#include "oe3d/learning/agent.h"

namespace oe3d::cli {

struct CacheOptions {
    std::string dir;  // empty = DefaultCacheDir()
    bool off = false;
    void Add(CLI::App& app);
    std::filesystem::path Resolve() const;  // empty path = no cache
};

// A dataset with its views' features.
struct EvaluationData {
    std::filesystem::path root;
    evaluation::LabelledSet set;
    std::vector<features::ViewFeatures> features;
    evaluation::CacheStats cache;
    double seconds = 0.0;
    std::vector<BadView> skipped;  // --skip-bad-views: the views left out (bad_views.h)
};

// Lists the dataset (io::LoadDataset) and loads every view's features through the cache; a view
// that cannot be read fails the command unless bad_views.skip (bad_views.h).
EvaluationData LoadEvaluationData(const std::filesystem::path& root,
                                  const features::FeatureParams& params,
                                  const std::filesystem::path& cache_dir, int threads,
                                  const BadViewOptions& bad_views = {});

// "a,b,c" -> {"a", "b", "c"}; every name must be a known method (InvalidArgument).
std::vector<std::string> ParseMethods(const std::string& single, const std::string& list);

}  // namespace oe3d::cli
