#include "eval_common.h"

#include <chrono>
#include <cstdio>
#include <mutex>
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

namespace {

// The views' features through the cache, kept there: a CachedFeatureSource over the dataset's
// views. When a view fails, every view is tried on its own to find all the bad ones (the good
// ones are in the cache the second time), then CheckViews' rules apply and the source is made
// over the views kept; `data` then describes those.
void OpenCachedFeatures(io::Dataset dataset, const features::FeatureParams& params,
                        const std::filesystem::path& cache_dir, int threads,
                        const BadViewOptions& options, EvaluationData& data) {
    const auto compute = evaluation::PipelineFeatures(params);
    auto files_of = [](const io::Dataset& d) {
        std::vector<std::filesystem::path> files;
        files.reserve(d.views.size());
        for (const auto& view : d.views) files.push_back(view.path);
        return files;
    };
    try {
        data.features = std::make_unique<evaluation::CachedFeatureSource>(
            files_of(dataset), params, cache_dir, threads, compute, &data.cache);
        data.set = evaluation::FromDataset(dataset);
        return;
    } catch (const InvalidArgument&) {
        throw;  // the parameters, not a view
    } catch (const Error&) {
        // Some view is bad: find them all, one view at a time.
    }
    const auto files = files_of(dataset);
    std::mutex lock;
    evaluation::CacheStats total;
    data.skipped = CheckViews(dataset, options, threads, [&](std::size_t i) {
        evaluation::CacheStats stats;
        evaluation::VisitFeatures(
            std::span(&files[i], 1), params, cache_dir, 1, compute,
            [](std::size_t, const std::string&, features::ViewFeatures&&) {}, &stats);
        std::lock_guard guard(lock);
        total.hits += stats.hits;
        total.computed += stats.computed;
        total.corrupt += stats.corrupt;
    });
    dataset = WithoutBadViews(dataset, data.skipped);
    data.features = std::make_unique<evaluation::CachedFeatureSource>(files_of(dataset), params,
                                                                      cache_dir, threads, compute);
    data.set = evaluation::FromDataset(dataset);
    data.cache = total;
}

}  // namespace

EvaluationData LoadEvaluationData(const std::filesystem::path& root,
                                  const features::FeatureParams& params,
                                  const std::filesystem::path& cache_dir, int threads,
                                  const BadViewOptions& bad_views) {
    const auto start = std::chrono::steady_clock::now();
    EvaluationData data;
    data.root = root;
    io::Dataset dataset = io::LoadDataset(root);
    Note("features of " + std::to_string(dataset.views.size()) + " views of " + root.string());
    if (cache_dir.empty()) {
        DatasetFeatures loaded =
            LoadDatasetFeatures(std::move(dataset), params, cache_dir, threads, bad_views);
        data.set = evaluation::FromDataset(loaded.dataset);
        data.held =
            std::make_shared<const std::vector<features::ViewFeatures>>(std::move(loaded.features));
        data.features = std::make_unique<evaluation::MemoryFeatureSource>(*data.held);
        data.cache = loaded.cache;
        data.skipped = std::move(loaded.skipped);
    } else {
        OpenCachedFeatures(std::move(dataset), params, cache_dir, threads, bad_views, data);
    }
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
