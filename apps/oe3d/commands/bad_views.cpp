#include "bad_views.h"

#include <cstdio>
#include <mutex>
#include <set>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/evaluation/dataset_views.h"

namespace oe3d::cli {

void BadViewOptions::Add(CLI::App& app) {
    app.add_flag("--skip-bad-views", skip,
                 "leave out the views that cannot be read (each reported on standard error and "
                 "in the JSON output) instead of stopping at the first");
}

std::vector<BadView> CheckViews(const io::Dataset& dataset, const BadViewOptions& options,
                                int threads, const std::function<void(std::size_t)>& load) {
    const std::size_t n = dataset.views.size();
    std::vector<std::string> errors(n);
    std::vector<char> failed(n, 0);
    ParallelForDynamic(n, threads, [&](std::size_t i) {
        try {
            load(i);
        } catch (const Error& error) {
            errors[i] = error.what();
            failed[i] = 1;
        }
    });
    std::vector<BadView> bad;
    for (std::size_t i = 0; i < n; ++i) {
        if (failed[i]) bad.push_back({dataset.views[i].relative, errors[i]});
    }
    if (bad.empty()) return bad;
    if (!options.skip) {
        throw InvalidInput(bad.front().error + " (" + std::to_string(bad.size()) + " of " +
                           std::to_string(n) + " views of " + dataset.root.string() +
                           " cannot be read; --skip-bad-views leaves them out)");
    }
    for (const auto& view : bad) {
        std::fprintf(stderr, "oe3d: skipping %s: %s\n", view.view.c_str(), view.error.c_str());
    }
    std::fprintf(stderr, "oe3d: skipped %zu of %zu views of %s\n", bad.size(), n,
                 dataset.root.string().c_str());
    if (bad.size() == n) {
        throw InvalidInput(dataset.root.string() + ": none of its " + std::to_string(n) +
                           " views can be read");
    }
    return bad;
}

io::Dataset WithoutBadViews(const io::Dataset& dataset, const std::vector<BadView>& bad) {
    std::set<std::string> drop;
    for (const auto& view : bad) drop.insert(view.view);
    return io::WithoutViews(dataset, drop);
}

nlohmann::json BadViewsJson(const std::vector<BadView>& bad) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& view : bad) out.push_back({{"view", view.view}, {"error", view.error}});
    return out;
}

DatasetFeatures LoadDatasetFeatures(io::Dataset dataset, const features::FeatureParams& params,
                                    const std::filesystem::path& cache_dir, int threads,
                                    const BadViewOptions& options) {
    const auto compute = evaluation::PipelineFeatures(params);
    DatasetFeatures out;
    std::vector<std::filesystem::path> files;
    for (const auto& view : dataset.views) files.push_back(view.path);
    try {
        out.features =
            evaluation::LoadFeatures(files, params, cache_dir, threads, compute, &out.cache);
        out.dataset = std::move(dataset);
        return out;
    } catch (const InvalidArgument&) {
        throw;  // the parameters, not a view
    } catch (const Error&) {
        // Some view is bad: find them all, one view at a time.
    }
    std::vector<features::ViewFeatures> features(files.size());
    std::mutex lock;
    evaluation::CacheStats total;
    out.skipped = CheckViews(dataset, options, threads, [&](std::size_t i) {
        evaluation::CacheStats stats;
        auto one = evaluation::LoadFeatures(std::span(&files[i], 1), params, cache_dir, 1, compute,
                                            &stats);
        features[i] = std::move(one.front());
        std::lock_guard guard(lock);
        total.hits += stats.hits;
        total.computed += stats.computed;
        total.corrupt += stats.corrupt;
    });
    std::set<std::string> drop;
    for (const auto& view : out.skipped) drop.insert(view.view);
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (drop.count(dataset.views[i].relative) == 0)
            out.features.push_back(std::move(features[i]));
    }
    out.dataset = io::WithoutViews(dataset, drop);
    out.cache = total;
    return out;
}

}  // namespace oe3d::cli
