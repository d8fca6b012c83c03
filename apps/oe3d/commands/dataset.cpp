// `oe3d dataset info DIR [--json] [--threads N] [--skip-bad-views]`: what a dataset folder holds
// (categories, instances and views per category) and how many points its views have, loading
// every view (PCD, PLY and Washington RGB-D crops).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "bad_views.h"
#include "command.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"

namespace oe3d::cli {
namespace {

struct Summary {
    std::string name;
    std::size_t views = 0;
    std::size_t instances = 0;
    std::size_t min = 0, median = 0, max = 0;  // points per view; median is the lower median
};

Summary Summarize(std::string name, std::vector<std::size_t> points,
                  const std::set<std::string>& instances) {
    Summary summary{std::move(name), points.size(), instances.size()};
    if (!points.empty()) {
        std::sort(points.begin(), points.end());
        summary.min = points.front();
        summary.median = points[(points.size() - 1) / 2];
        summary.max = points.back();
    }
    return summary;
}

nlohmann::json ToJson(const Summary& s) {
    return {{"name", s.name},
            {"views", s.views},
            {"instances", s.instances},
            {"points", {{"min", s.min}, {"median", s.median}, {"max", s.max}}}};
}

int RunInfo(const std::string& root, bool json, int threads, const BadViewOptions& bad_views) {
    if (threads < 0) throw InvalidArgument("--threads must be 0 (all cores) or more");
    const io::Dataset listed = io::LoadDataset(root);
    std::vector<std::size_t> listed_points(listed.views.size());
    const auto skipped = CheckViews(listed, bad_views, threads, [&](std::size_t i) {
        listed_points[i] = io::LoadCloud(listed.views[i].path).size();
    });
    const io::Dataset dataset = WithoutBadViews(listed, skipped);
    std::vector<std::size_t> points;
    for (std::size_t i = 0, s = 0; i < listed.views.size(); ++i) {
        if (s < skipped.size() && skipped[s].view == listed.views[i].relative) {
            ++s;
            continue;
        }
        points.push_back(listed_points[i]);
    }
    const std::size_t n = dataset.views.size();

    std::vector<Summary> categories;
    std::set<std::string> all_instances;
    for (std::size_t c = 0; c < dataset.categories.size(); ++c) {
        std::vector<std::size_t> category_points;
        std::set<std::string> instances;
        for (std::size_t i = 0; i < n; ++i) {
            const auto& view = dataset.views[i];
            if (view.category != static_cast<int>(c)) continue;
            category_points.push_back(points[i]);
            if (!view.instance.empty()) {
                instances.insert(view.instance);
                all_instances.insert(dataset.categories[c] + "/" + view.instance);
            }
        }
        categories.push_back(Summarize(dataset.categories[c], category_points, instances));
    }
    Summary total = Summarize("all", points, {});
    total.instances = all_instances.size();

    if (json) {
        nlohmann::json out = {{"root", dataset.root.string()},
                              {"has_instances", dataset.has_instances()},
                              {"views", total.views},
                              {"instances", total.instances},
                              {"points", ToJson(total)["points"]},
                              {"categories", nlohmann::json::array()},
                              {"skipped_views", BadViewsJson(skipped)}};
        for (const auto& s : categories) out["categories"].push_back(ToJson(s));
        std::cout << out.dump(2) << "\n";
        return 0;
    }
    std::printf("%s: %zu categories, %zu views, %s\n", dataset.root.string().c_str(),
                categories.size(), total.views,
                dataset.has_instances()
                    ? (std::to_string(total.instances) + " instances").c_str()
                    : "no instances (views without an instance folder or instances.tsv)");
    std::size_t width = 8;
    for (const auto& s : categories) width = std::max(width, s.name.size());
    const int w = static_cast<int>(width);
    std::printf("%-*s %7s %9s %12s %12s %12s\n", w, "category", "views", "instances", "min points",
                "median", "max");
    for (const auto& s : categories) {
        std::printf("%-*s %7zu %9zu %12zu %12zu %12zu\n", w, s.name.c_str(), s.views, s.instances,
                    s.min, s.median, s.max);
    }
    std::printf("%-*s %7zu %9zu %12zu %12zu %12zu\n", w, "all", total.views, total.instances,
                total.min, total.median, total.max);
    if (!skipped.empty()) {
        std::printf("skipped %zu bad views (--skip-bad-views), first: %s\n", skipped.size(),
                    skipped.front().view.c_str());
    }
    return 0;
}

std::function<int()> Setup(CLI::App& app) {
    app.require_subcommand(1);
    auto* info = app.add_subcommand(
        "info", "Categories, instances, views and points per view of a dataset folder");
    auto root = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    auto threads = std::make_shared<int>(0);
    auto bad_views = std::make_shared<BadViewOptions>();
    info->add_option("DIR", *root,
                     "Dataset root: <DIR>/<category>/**/<view>.pcd|.ply|_depthcrop.png")
        ->required();
    bad_views->Add(*info);
    info->add_flag("--json", *json, "Print JSON instead of a table");
    info->add_option("--threads", *threads, "Threads for loading the views (0 = all cores)")
        ->capture_default_str();
    return [info, root, json, threads, bad_views]() {
        if (info->parsed()) return RunInfo(*root, *json, *threads, *bad_views);
        return 2;
    };
}

}  // namespace

OE3D_COMMAND("dataset", "Inspect a dataset folder (oe3d dataset info DIR)", Setup);

}  // namespace oe3d::cli
