#include "eval_common.h"

#include <chrono>
#include <cstdio>
#include <sstream>

#include "command.h"
#include "oe3d/core/error.h"
#include "oe3d/evaluation/dataset_views.h"
#include "oe3d/io/dataset.h"
#include "oe3d/representation/method.h"

namespace oe3d::cli {

void CacheOptions::Add(CLI::App& app) {
    app.add_option("--cache", dir, "feature cache folder (default $XDG_CACHE_HOME/oe3d/features)");
    app.add_flag("--no-cache", off, "compute every view's features, cache nothing");
}

std::filesystem::path CacheOptions::Resolve() const {
    if (off) return {};
    if (!dir.empty()) return dir;
    return evaluation::DefaultCacheDir();
}

EvaluationData LoadEvaluationData(const std::filesystem::path& root,
                                  const features::FeatureParams& params,
                                  const std::filesystem::path& cache_dir, int threads,
                                  const BadViewOptions& bad_views) {
    const auto start = std::chrono::steady_clock::now();
    EvaluationData data;
    data.root = root;
    io::Dataset dataset = io::LoadDataset(root);
    Note("features of " + std::to_string(dataset.views.size()) + " views of " + root.string());
    DatasetFeatures loaded =
        LoadDatasetFeatures(std::move(dataset), params, cache_dir, threads, bad_views);
    data.set = evaluation::FromDataset(loaded.dataset);
    data.features = std::move(loaded.features);
    data.cache = loaded.cache;
    data.skipped = std::move(loaded.skipped);
    data.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    Note("features: " + DurationText(data.seconds) + " (" + std::to_string(data.cache.hits) +
         " cached, " + std::to_string(data.cache.computed) + " computed)");
    return data;
}

std::vector<std::string> ParseMethods(const std::string& single, const std::string& list) {
    std::vector<std::string> methods;
    if (!list.empty()) {
        std::stringstream in(list);
        std::string name;
        while (std::getline(in, name, ',')) {
            if (!name.empty()) methods.push_back(name);
        }
    } else {
        methods.push_back(single);
    }
    const auto known = representation::MethodNames();
    for (const auto& m : methods) {
        if (std::find(known.begin(), known.end(), m) == known.end()) {
            throw InvalidArgument("--method: unknown method '" + m +
                                  "' (bow, lda, local-lda, generic, hybrid, race)");
        }
    }
    if (methods.empty()) throw InvalidArgument("--methods: no method named");
    return methods;
}

}  // namespace oe3d::cli
