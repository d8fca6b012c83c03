// oe3d evaluate crossval|open-ended DATASET --method M ...: the paper's two evaluations
// (docs/evaluation.md). Prints a summary; --json OUT writes every number.
#include <chrono>
#include <cstdio>
#include <memory>

#include "command.h"
#include "eval_common.h"
#include "oe3d/core/error.h"
#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/evaluation/open_ended.h"
#include "oe3d/evaluation/results_json.h"

namespace oe3d::cli {
namespace {

struct EvaluateOptions {
    std::string dataset;
    std::string method = "hybrid";
    std::string methods;
    std::string json;
    std::string split = "view";
    int folds = 10;
    int runs = 10;
    int threads = 0;
    std::uint64_t seed = 1;
    double pool_fraction = 0.75;
    evaluation::TeacherParams teacher;
    AgentOptions agent;
    CacheOptions cache;
};

void AddCommon(CLI::App& sub, EvaluateOptions& o) {
    sub.add_option("DATASET", o.dataset, "dataset folder (<category>/<view>.pcd)")->required();
    sub.add_option("--method", o.method, "bow, lda, local-lda, generic, hybrid or race");
    sub.add_option("--methods", o.methods, "several methods, comma-separated, on the same folds");
    sub.add_option("--seed", o.seed, "seed of the folds / runs and of the pools");
    sub.add_option("--json", o.json, "write every number to this JSON file");
    sub.add_option("--threads", o.threads, "threads (0 = every core)");
    sub.add_option("--pool-fraction", o.pool_fraction, "fraction of views in the dictionary pool");
    o.cache.Add(sub);
    o.agent.Add(sub);
}

nlohmann::json Wrap(std::vector<nlohmann::json> results) {
    if (results.size() == 1) return results.front();
    return {{"format_version", evaluation::kResultFormatVersion}, {"results", results}};
}

nlohmann::json DataJson(const EvaluationData& data) {
    return {{"dataset", data.root.string()},
            {"views", data.set.size()},
            {"features",
             {{"seconds", data.seconds},
              {"cache_hits", data.cache.hits},
              {"computed", data.cache.computed}}}};
}

// The closing line of an evaluation (feature and total times) and its JSON file.
template <typename Data>
int Finish(std::chrono::steady_clock::time_point start, const Data& data,
           std::vector<nlohmann::json> results, const std::string& json_path) {
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("features %.2f s (%d cached, %d computed); total %.2f s\n", data.seconds,
                data.cache.hits, data.cache.computed, total);
    if (!json_path.empty()) {
        for (auto& r : results) r["total_seconds"] = total;
        evaluation::WriteJson(json_path, Wrap(std::move(results)));
    }
    return 0;
}

int RunCrossval(const EvaluateOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    const auto methods = ParseMethods(o.method, o.methods);
    auto params = o.agent.Params();
    evaluation::CrossValParams cv;
    cv.folds = o.folds;
    cv.seed = o.seed;
    cv.split = evaluation::ParseSplitKind(o.split);
    cv.pool_fraction = o.pool_fraction;
    cv.threads = o.threads;
    cv.Validate();
    params.method.method = methods.front();
    params.Validate();
    const auto data = LoadEvaluationData(o.dataset, params.features, o.cache.Resolve(), o.threads);
    std::vector<nlohmann::json> results;
    std::printf("%-10s %-8s %5s  %-15s %8s %8s\n", "method", "split", "folds", "accuracy",
                "overall", "seconds");
    for (const auto& method : methods) {
        params.method.method = method;
        Progress("cross-validation of " + method);
        const auto result = evaluation::CrossValidate(data.set, data.features, params, cv);
        std::printf("%-10s %-8s %5d  %.4f ± %.4f  %8.4f %8.2f\n", method.c_str(), o.split.c_str(),
                    cv.folds, result.accuracy.mean, result.accuracy.std,
                    result.confusion.Accuracy(), result.seconds);
        auto json = evaluation::ToJson(result);
        json.update(DataJson(data));
        results.push_back(std::move(json));
    }
    return Finish(start, data, std::move(results), o.json);
}

int RunOpenEndedCommand(const EvaluateOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    const auto methods = ParseMethods(o.method, o.methods);
    auto params = o.agent.Params();
    evaluation::OpenEndedParams protocol;
    protocol.runs = o.runs;
    protocol.teacher = o.teacher;
    protocol.teacher.seed = o.seed;
    protocol.pool_fraction = o.pool_fraction;
    protocol.threads = o.threads;
    protocol.Validate();
    params.method.method = methods.front();
    params.Validate();
    const auto data = LoadEvaluationData(o.dataset, params.features, o.cache.Resolve(), o.threads);
    std::vector<nlohmann::json> results;
    std::printf("%-10s %4s  %-17s %-13s %-13s %-13s %-13s %8s\n", "method", "runs", "QCI", "ALC",
                "AIC", "GCA", "APA", "seconds");
    for (const auto& method : methods) {
        params.method.method = method;
        Progress("open-ended runs of " + method);
        const auto result = evaluation::RunOpenEnded(data.set, data.features, params, protocol);
        const auto& s = result.summary;
        std::printf(
            "%-10s %4d  %7.1f ± %-7.1f %5.2f ± %-5.2f %5.2f ± %-5.2f %5.3f ± %-5.3f %5.3f ± %-5.3f "
            "%8.2f\n",
            method.c_str(), protocol.runs, s.qci.mean, s.qci.std, s.alc.mean, s.alc.std, s.aic.mean,
            s.aic.std, s.gca.mean, s.gca.std, s.apa.mean, s.apa.std, result.seconds);
        auto json = evaluation::ToJson(result);
        json.update(DataJson(data));
        results.push_back(std::move(json));
    }
    return Finish(start, data, std::move(results), o.json);
}

std::function<int()> SetupEvaluate(CLI::App& app) {
    auto o = std::make_shared<EvaluateOptions>();
    app.require_subcommand(1);
    auto* crossval =
        app.add_subcommand("crossval", "seeded stratified k-fold cross-validation (Table II)");
    AddCommon(*crossval, *o);
    crossval->add_option("--folds", o->folds, "number of folds");
    crossval->add_option("--split", o->split,
                         "view (the paper) or instance (whole objects held out)");
    auto* open = app.add_subcommand("open-ended", "the simulated-teacher protocol (Table III)");
    AddCommon(*open, *o);
    open->add_option("--runs", o->runs, "number of runs");
    open->add_option("--tau", o->teacher.tau, "protocol threshold");
    open->add_option("--break-questions", o->teacher.break_questions,
                     "questions after the 3n window before the break-point");
    return
        [o, crossval]() { return crossval->parsed() ? RunCrossval(*o) : RunOpenEndedCommand(*o); };
}

}  // namespace

OE3D_COMMAND("evaluate", "cross-validation and the open-ended protocol on a dataset",
             SetupEvaluate);

}  // namespace oe3d::cli
