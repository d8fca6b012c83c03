// A short example of the evaluation library: the paper's cross-validation of several methods
// on a dataset (restaurant20 by default), with the same folds, pools and seeds as
// `oe3d evaluate crossval` (it calls the same evaluation::CrossValidate), printing one line per
// method. The official command, with result files, is `oe3d evaluate`; this shows the calls.
//
//   oe3d_example_crossval [--data DIR] [--methods bow,hybrid] [--folds 10] [--seed 1]
//                         [--split view|instance] [--threads 0] [--cache DIR]
//                         [--<agent parameter> VALUE]...
//
// --seed seeds every random choice (the folds, the pools and the methods), as in `oe3d
// evaluate`; agent parameters are spelled as there (--specific-neighbours 3, --voxel-size 0.02).
// Features are cached in --cache (default $XDG_CACHE_HOME/oe3d/features, the command's cache).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/evaluation/dataset_views.h"
#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/io/dataset.h"
#include "oe3d/learning/agent.h"

namespace {

struct Options {
    std::filesystem::path data;
    std::vector<std::string> methods = {"bow", "generic", "hybrid", "race"};
    oe3d::evaluation::CrossValParams cv;
    std::filesystem::path cache = oe3d::evaluation::DefaultCacheDir();
    std::vector<std::pair<std::string, std::string>> params;  // agent field -> text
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

bool IsAgentField(const std::string& name) {
    for (const auto& [field, value] : oe3d::learning::AgentParams{}.Fields()) {
        if (field == name) return true;
    }
    return false;
}

Options Parse(int argc, char** argv) {
    Options options;
    const char* root = std::getenv("OE3D_DATA_DIR");
    options.data = std::filesystem::path(root ? root : "../shared/data") / "restaurant20";
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw oe3d::InvalidArgument(arg + ": needs a value");
            return argv[++i];
        };
        std::string field = arg.size() > 2 ? arg.substr(2) : "";
        for (auto& c : field) c = c == '-' ? '_' : c;
        if (arg == "--data") {
            options.data = value();
        } else if (arg == "--methods") {
            options.methods = Split(value(), ',');
        } else if (arg == "--folds") {
            options.cv.folds = std::stoi(value());
        } else if (arg == "--seed") {
            options.cv.seed = std::stoull(value());
        } else if (arg == "--split") {
            options.cv.split = oe3d::evaluation::ParseSplitKind(value());
        } else if (arg == "--threads") {
            options.cv.threads = std::stoi(value());
        } else if (arg == "--cache") {
            options.cache = value();
        } else if (arg.rfind("--", 0) == 0 && IsAgentField(field) && field != "method" &&
                   field != "seed" && field != "threads") {
            options.params.emplace_back(field, value());
        } else {
            throw oe3d::InvalidArgument("unknown option " + arg);
        }
    }
    options.cv.Validate();
    return options;
}

int Run(int argc, char** argv) {
    const Options options = Parse(argc, argv);
    oe3d::learning::AgentParams params;
    for (const auto& [name, value] : options.params) params.Set(name, value);
    params.method.seed = options.cv.seed;  // the study's seed seeds the methods too
    params.Validate();

    const auto set = oe3d::evaluation::FromDataset(oe3d::io::LoadDataset(options.data));
    const auto features = oe3d::evaluation::LoadFeatures(
        set.files, params.features, options.cache, options.cv.threads,
        oe3d::evaluation::PipelineFeatures(params.features));
    std::printf("%s: %zu views, %d categories, %d-fold %s, seed %llu\n",
                options.data.string().c_str(), set.size(), set.NumCategories(), options.cv.folds,
                std::string(oe3d::evaluation::SplitKindName(options.cv.split)).c_str(),
                static_cast<unsigned long long>(options.cv.seed));
    for (const auto& [name, value] : options.params) {
        std::printf("  %s = %s\n", name.c_str(), value.c_str());
    }
    for (const auto& method : options.methods) {
        auto method_params = params;
        method_params.method.method = method;
        // A parameter the method ignores is an error naming the methods that read it.
        std::vector<std::string> given;
        for (const auto& [name, value] : options.params) given.push_back(name);
        method_params.RejectIgnored(given);
        const auto result =
            oe3d::evaluation::CrossValidate(set, features, method_params, options.cv);
        double low = 1.0, high = 0.0;
        for (const auto& fold : result.folds) {
            low = std::min(low, fold.accuracy);
            high = std::max(high, fold.accuracy);
        }
        std::printf("%-10s accuracy %.4f +- %.4f  (folds %.3f-%.3f)  %.1f s\n", method.c_str(),
                    result.accuracy.mean, result.accuracy.std, low, high, result.seconds);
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
        std::fprintf(stderr, "oe3d_example_crossval: internal error: %s\n", error.what());
        return 70;
    }
}
