// A quick accuracy harness (a developer tool; the official protocol is `oe3d evaluate`):
// seeded stratified k-fold cross-validation of every method on a dataset (restaurant20 by
// default). Features are extracted once per feature setting and cached in --cache (default
// /tmp). For each fold, the pool is 75% of the training views (seeded), each category is taught
// all its training views at once, and every test view is recognised.
//
//   oe3d_example_crossval [--data DIR] [--methods bow,hybrid] [--folds 10] [--seed 1]
//                         [--objects] [--threads 2] [--set name=value]...
//
// --objects holds out whole physical objects (fold = instance index mod folds) instead of
// random views. Prints one line per method: mean accuracy over folds and its range.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/core/random.h"
#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/learning/agent.h"

namespace {

using oe3d::FeatureMatrix;
using oe3d::features::ViewFeatures;

struct Options {
    std::filesystem::path data;
    std::vector<std::string> methods = {"bow", "generic", "hybrid", "race"};
    int folds = 10;
    std::uint64_t seed = 1;
    bool objects = false;
    int threads = 2;
    std::filesystem::path cache = "/tmp";
    std::vector<std::pair<std::string, std::string>> sets;
};

std::vector<std::string> Split(const std::string& text, char by) {
    std::vector<std::string> parts;
    std::stringstream stream(text);
    std::string part;
    while (std::getline(stream, part, by)) {
        if (!part.empty()) parts.push_back(part);
    }
    return parts;
}

Options Parse(int argc, char** argv) {
    Options options;
    const char* root = std::getenv("OE3D_DATA_DIR");
    options.data = std::filesystem::path(root ? root : "/work/shared/data") / "restaurant20";
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw oe3d::InvalidArgument(arg + ": needs a value");
            return argv[++i];
        };
        if (arg == "--data") {
            options.data = value();
        } else if (arg == "--methods") {
            options.methods = Split(value(), ',');
        } else if (arg == "--folds") {
            options.folds = std::stoi(value());
        } else if (arg == "--seed") {
            options.seed = std::stoull(value());
        } else if (arg == "--objects") {
            options.objects = true;
        } else if (arg == "--threads") {
            options.threads = std::stoi(value());
        } else if (arg == "--cache") {
            options.cache = value();
        } else if (arg == "--set") {
            const std::string pair = value();
            const auto eq = pair.find('=');
            if (eq == std::string::npos) throw oe3d::InvalidArgument("--set " + pair + ": no =");
            options.sets.emplace_back(pair.substr(0, eq), pair.substr(eq + 1));
        } else {
            throw oe3d::InvalidArgument("unknown option " + arg);
        }
    }
    if (options.folds < 2) throw oe3d::InvalidArgument("--folds must be at least 2");
    return options;
}

// Features of every view, cached in one file per (dataset, feature parameters).
std::vector<ViewFeatures> Features(const oe3d::io::Dataset& dataset,
                                   const oe3d::features::FeatureParams& params,
                                   const Options& options) {
    const std::string key = dataset.root.string() + "|" + params.Key();
    const auto cache =
        options.cache / ("oe3d_crossval_" + std::to_string(std::hash<std::string>{}(key)) + ".bin");
    std::vector<ViewFeatures> views(dataset.views.size());
    if (std::ifstream file{cache, std::ios::binary}) {
        std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)), {});
        oe3d::ByteReader in(bytes, cache.string());
        in.ExpectHeader("OEXC", 1);
        if (in.GetString() == key && in.Get<std::uint64_t>() == views.size()) {
            for (auto& view : views) {
                view.keypoints = in.GetMatrix();
                view.spin_images = in.GetMatrix();
                view.colour = in.GetVector();
            }
            return views;
        }
    }
    const auto start = std::chrono::steady_clock::now();
    oe3d::ParallelForDynamic(views.size(), options.threads, [&](std::size_t v) {
        views[v] =
            oe3d::features::ExtractFeatures(oe3d::io::LoadCloud(dataset.views[v].path), params);
    });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "features: %zu views in %.1f s\n", views.size(), seconds);
    oe3d::ByteWriter out;
    out.Header("OEXC", 1);
    out.PutString(key);
    out.Put<std::uint64_t>(views.size());
    for (const auto& view : views) {
        out.PutMatrix(view.keypoints);
        out.PutMatrix(view.spin_images);
        out.PutVector(view.colour);
    }
    std::ofstream file(cache, std::ios::binary);
    file.write(reinterpret_cast<const char*>(out.bytes().data()),
               static_cast<std::streamsize>(out.bytes().size()));
    return views;
}

// fold[v] for every view: stratified by category (views shuffled per category, dealt round
// robin), or by physical object with --objects.
std::vector<int> Folds(const oe3d::io::Dataset& dataset, const Options& options) {
    std::vector<int> fold(dataset.views.size(), 0);
    oe3d::Rng rng(options.seed);
    for (std::size_t c = 0; c < dataset.categories.size(); ++c) {
        std::vector<std::size_t> members;
        for (std::size_t v = 0; v < dataset.views.size(); ++v) {
            if (dataset.views[v].category == static_cast<int>(c)) members.push_back(v);
        }
        if (options.objects) {
            std::map<std::string, int> objects;
            for (std::size_t v : members) objects.emplace(dataset.views[v].instance, 0);
            int next = 0;
            for (auto& [name, index] : objects) index = next++;
            for (std::size_t v : members) {
                fold[v] = objects[dataset.views[v].instance] % options.folds;
            }
            continue;
        }
        rng.Shuffle(std::span<std::size_t>(members));
        for (std::size_t i = 0; i < members.size(); ++i) {
            fold[members[i]] = static_cast<int>(i % static_cast<std::size_t>(options.folds));
        }
    }
    return fold;
}

// Accuracy of one method on one fold.
double RunFold(const oe3d::io::Dataset& dataset, const std::vector<ViewFeatures>& views,
               const std::vector<int>& fold, int test_fold, oe3d::learning::AgentParams params,
               std::uint64_t seed) {
    std::vector<std::size_t> train;
    std::vector<std::size_t> test;
    for (std::size_t v = 0; v < views.size(); ++v) {
        (fold[v] == test_fold ? test : train).push_back(v);
    }
    // The pool: 75% of the training views, seeded per fold.
    std::vector<std::size_t> pool_views(train);
    oe3d::Rng rng = oe3d::Rng(seed).Fork(static_cast<std::uint64_t>(test_fold));
    rng.Shuffle(std::span<std::size_t>(pool_views));
    pool_views.resize(pool_views.size() * 3 / 4);
    std::sort(pool_views.begin(), pool_views.end());
    FeatureMatrix pool;
    if (oe3d::representation::NeedsPool(params.method.method)) {
        Eigen::Index rows = 0;
        for (std::size_t v : pool_views) rows += views[v].spin_images.rows();
        pool.resize(rows, views[train.front()].spin_images.cols());
        Eigen::Index at = 0;
        for (std::size_t v : pool_views) {
            pool.middleRows(at, views[v].spin_images.rows()) = views[v].spin_images;
            at += views[v].spin_images.rows();
        }
    }
    params.method.seed = seed + static_cast<std::uint64_t>(test_fold);
    oe3d::learning::Agent agent(params, pool);
    for (std::size_t c = 0; c < dataset.categories.size(); ++c) {
        std::vector<ViewFeatures> taught;
        for (std::size_t v : train) {
            if (dataset.views[v].category == static_cast<int>(c)) taught.push_back(views[v]);
        }
        agent.Teach(dataset.categories[c], taught);
    }
    int correct = 0;
    for (std::size_t v : test) {
        const auto result = agent.Recognize(views[v]);
        correct += result.category == dataset.categories[dataset.views[v].category] ? 1 : 0;
    }
    return static_cast<double>(correct) / static_cast<double>(test.size());
}

int Run(int argc, char** argv) {
    const Options options = Parse(argc, argv);
    oe3d::learning::AgentParams params;
    for (const auto& [name, value] : options.sets) params.Set(name, value);
    params.method.threads = 1;
    params.features.threads = 1;
    params.Validate();
    const auto dataset = oe3d::io::LoadDataset(options.data);
    if (options.objects && !dataset.has_instances()) {
        throw oe3d::InvalidInput(options.data.string() + ": --objects needs instances");
    }
    const auto views = Features(dataset, params.features, options);
    const auto fold = Folds(dataset, options);
    std::printf("%s: %zu views, %zu categories, %d-fold %s, seed %llu\n",
                options.data.string().c_str(), views.size(), dataset.categories.size(),
                options.folds, options.objects ? "object-held-out" : "view-level",
                static_cast<unsigned long long>(options.seed));
    for (const auto& [name, value] : options.sets) {
        std::printf("  %s = %s\n", name.c_str(), value.c_str());
    }
    for (const auto& method : options.methods) {
        auto method_params = params;
        method_params.method.method = method;
        method_params.Validate();
        std::vector<double> accuracy(static_cast<std::size_t>(options.folds));
        const auto start = std::chrono::steady_clock::now();
        oe3d::ParallelForDynamic(accuracy.size(), options.threads, [&](std::size_t f) {
            accuracy[f] =
                RunFold(dataset, views, fold, static_cast<int>(f), method_params, options.seed);
        });
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        double mean = 0.0;
        for (double a : accuracy) mean += a;
        mean /= static_cast<double>(accuracy.size());
        const auto [low, high] = std::minmax_element(accuracy.begin(), accuracy.end());
        std::printf("%-10s accuracy %.4f  (folds %.3f-%.3f)  %.1f s\n", method.c_str(), mean, *low,
                    *high, seconds);
        std::fflush(stdout);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        return Run(argc, argv);
    } catch (const oe3d::InvalidArgument& error) {
        std::fprintf(stderr, "oe3d_example_crossval: %s\n", error.what());
        return 2;
    } catch (const oe3d::Error& error) {
        std::fprintf(stderr, "oe3d_example_crossval: %s\n", error.what());
        return 1;
    } catch (const std::exception& error) {
        std::fprintf(stderr, "oe3d_example_crossval: %s\n", error.what());
        return 1;
    }
}
