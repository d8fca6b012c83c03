// oe3d evaluate crossval|open-ended DATASET --method M ...: the paper's two evaluations
// (docs/evaluation.md). Prints a table, or with --json the result file's JSON on stdout;
// --out FILE writes the result file ({"format_version", "results": [one per method]}).
// Progress lines (one per fold or run) go to standard error.
#include <chrono>
#include <cstdio>
#include <memory>

#include "agent_options.h"
#include "command.h"
#include "eval_common.h"
#include "oe3d/core/error.h"
#include "oe3d/dictionary/kmeans.h"
#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/evaluation/open_ended.h"
#include "oe3d/evaluation/results_json.h"
#include "oe3d/evaluation/sweep.h"

namespace oe3d::cli {
namespace {

struct EvaluateOptions {
    std::string dataset;
    std::string method;  // empty: the preset's method, else hybrid
    std::string methods;
    std::string out;
    bool json = false;
    std::string split = "view";
    int folds = 10;
    int runs = 10;
    int first_run = 0;
    int threads = 0;
    int parallel_folds = 0;
    std::uint64_t seed = 1;
    double pool_fraction = 0.75;
    std::int64_t pool_max_rows = evaluation::kDefaultPoolMaxRows;
    evaluation::TeacherParams teacher;
    AgentOptions agent;
    CacheOptions cache;
    BadViewOptions bad_views;
};

void AddCommon(CLI::App& sub, EvaluateOptions& o) {
    sub.add_option("DATASET", o.dataset, "dataset folder (<category>/<view>.pcd)")->required();
    sub.add_option("--method", o.method,
                   "bow, lda, local-lda, generic, hybrid, race or esf (default: the --preset's "
                   "method, else hybrid)");
    sub.add_option("--methods", o.methods,
                   "several methods, comma-separated, on the same folds (instead of --method)")
        ->excludes("--method");
    sub.add_option("--seed", o.seed,
                   "seed of every random choice: the folds or runs, the pools and the methods "
                   "(agent parameter seed)")
        ->capture_default_str();
    sub.add_flag("--json", o.json,
                 "print the result file's JSON on stdout instead of the table (to write the file: "
                 "--out FILE)");
    sub.add_option("--out", o.out,
                   "write the results to this JSON file ({\"format_version\", \"results\": [...]})")
        ->type_name("FILE");
    sub.add_option("--threads", o.threads, "threads (0 = every core)")->capture_default_str();
    sub.add_option("--pool-fraction", o.pool_fraction, "fraction of views in the dictionary pool")
        ->capture_default_str();
    sub.add_option("--pool-max-rows", o.pool_max_rows,
                   "at most this many spin images in the dictionary pool: the pool's views are "
                   "taken in their seeded order while they fit")
        ->capture_default_str();
    o.cache.Add(sub);
    o.bad_views.Add(sub);
    o.agent.Add(sub, AgentOptions::Fields::kAll, {"method", "seed", "threads"});
}

nlohmann::json DataJson(const EvaluationData& data) {
    return {{"dataset", data.root.string()},
            {"views", data.set.size()},
            {"features",
             {{"seconds", data.seconds},
              {"cache_hits", data.cache.hits},
              {"computed", data.cache.computed}}},
            {"skipped_views", BadViewsJson(data.skipped)}};
}

// The methods to run: --methods, else --method, else the preset's method, else hybrid.
std::vector<std::string> Methods(const EvaluateOptions& o) {
    return ParseMethods(o.method.empty() ? o.agent.PresetMethod("hybrid") : o.method, o.methods);
}

// The agent's parameters of every method to run: the command line's (over the preset's),
// seeded by --seed.
learning::AgentParams MethodParams(const EvaluateOptions& o, const std::string& method) {
    auto params = o.agent.Params();
    params.method.method = method;
    params.method.seed = o.seed;
    params.Validate();
    params.RejectIgnored(o.agent.Given());
    return params;
}

// The closing line of an evaluation (feature and total times), the result file and --json.
template <typename Data>
int Finish(std::chrono::steady_clock::time_point start, const Data& data,
           std::vector<nlohmann::json> results, const EvaluateOptions& o) {
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!o.json) {
        std::printf("features %.2f s (%d cached, %d computed); total %.2f s\n", data.seconds,
                    data.cache.hits, data.cache.computed, total);
    }
    for (auto& r : results) r["total_seconds"] = total;
    const auto file = evaluation::ResultFile(std::move(results));
    if (!o.out.empty()) evaluation::WriteJson(o.out, file);
    if (o.json) std::printf("%s\n", file.dump(2).c_str());
    return 0;
}

int RunCrossval(const EvaluateOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    const auto methods = Methods(o);
    evaluation::CrossValParams cv;
    cv.folds = o.folds;
    cv.seed = o.seed;
    cv.split = evaluation::ParseSplitKind(o.split);
    cv.pool_fraction = o.pool_fraction;
    cv.pool_max_rows = o.pool_max_rows;
    cv.threads = o.threads;
    cv.parallel_folds = o.parallel_folds;
    cv.Validate();
    std::vector<learning::AgentParams> params;
    for (const auto& method : methods) params.push_back(MethodParams(o, method));
    const auto data = LoadEvaluationData(o.dataset, learning::Extraction(params), o.cache.Resolve(),
                                         o.threads, o.bad_views);
    std::vector<nlohmann::json> results;
    if (!o.json) {
        std::printf("%-10s %-8s %5s  %-15s %8s %8s\n", "method", "split", "folds", "accuracy",
                    "overall", "seconds");
    }
    // Methods evaluated on the same folds and pools share their k-means runs where the data,
    // words and seed agree (bit for bit: dictionary::KMeansMemoScope).
    const dictionary::KMeansMemoScope memo(methods.size() > 1 ? evaluation::kSweepKMeansMemoBytes
                                                              : 0);
    for (std::size_t m = 0; m < methods.size(); ++m) {
        cv.progress = ProgressLines("crossval " + methods[m]);
        const auto result = evaluation::CrossValidate(data.set, *data.features, params[m], cv);
        if (!o.json) {
            std::printf("%-10s %-8s %5d  %.4f ± %.4f  %8.4f %8.2f\n", methods[m].c_str(),
                        o.split.c_str(), cv.folds, result.accuracy.mean, result.accuracy.std,
                        result.confusion.Accuracy(), result.seconds);
            std::fflush(stdout);
        }
        auto json = evaluation::ToJson(result);
        json.update(DataJson(data));
        if (!o.agent.preset().empty()) json["preset"] = o.agent.preset();
        results.push_back(std::move(json));
    }
    return Finish(start, data, std::move(results), o);
}

int RunOpenEndedCommand(const EvaluateOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    const auto methods = Methods(o);
    evaluation::OpenEndedParams protocol;
    protocol.runs = o.runs;
    protocol.first_run = o.first_run;
    protocol.teacher = o.teacher;
    protocol.teacher.seed = o.seed;
    protocol.pool_fraction = o.pool_fraction;
    protocol.pool_max_rows = o.pool_max_rows;
    protocol.threads = o.threads;
    protocol.Validate();
    std::vector<learning::AgentParams> params;
    for (const auto& method : methods) params.push_back(MethodParams(o, method));
    const auto data = LoadEvaluationData(o.dataset, learning::Extraction(params), o.cache.Resolve(),
                                         o.threads, o.bad_views);
    std::vector<nlohmann::json> results;
    if (!o.json) {
        std::printf("%-10s %4s  %-17s %-13s %-13s %-13s %-13s %8s\n", "method", "runs", "QCI",
                    "ALC", "AIC", "GCA", "APA", "seconds");
    }
    // Every run's agent clusters the same pool with the same seed, and methods share theirs:
    // the k-means runs once per method (or once for several) instead of once per run.
    const dictionary::KMeansMemoScope memo(evaluation::kSweepKMeansMemoBytes);
    for (std::size_t m = 0; m < methods.size(); ++m) {
        protocol.progress = ProgressLines("open-ended " + methods[m]);
        const auto result = evaluation::RunOpenEnded(data.set, *data.features, params[m], protocol);
        const auto& s = result.summary;
        if (!o.json) {
            std::printf(
                "%-10s %4d  %7.1f ± %-7.1f %5.2f ± %-5.2f %5.2f ± %-5.2f %5.3f ± %-5.3f %5.3f ± "
                "%-5.3f %8.2f\n",
                methods[m].c_str(), protocol.runs, s.qci.mean, s.qci.std, s.alc.mean, s.alc.std,
                s.aic.mean, s.aic.std, s.gca.mean, s.gca.std, s.apa.mean, s.apa.std,
                result.seconds);
            std::fflush(stdout);
        }
        auto json = evaluation::ToJson(result);
        json.update(DataJson(data));
        if (!o.agent.preset().empty()) json["preset"] = o.agent.preset();
        results.push_back(std::move(json));
    }
    return Finish(start, data, std::move(results), o);
}

std::function<int()> SetupEvaluate(CLI::App& app) {
    auto o = std::make_shared<EvaluateOptions>();
    app.require_subcommand(1);
    SetExample(app,
               "oe3d evaluate crossval restaurant20 --methods bow,hybrid --seed 1 --out cv.json\n"
               "  oe3d evaluate open-ended restaurant20 --method hybrid --runs 10 --out oe.json");
    auto* crossval =
        app.add_subcommand("crossval", "seeded stratified k-fold cross-validation (Table II)");
    AddCommon(*crossval, *o);
    crossval->add_option("--folds", o->folds, "number of folds")->capture_default_str();
    crossval
        ->add_option("--parallel-folds", o->parallel_folds,
                     "folds at once (0 = --threads): each holds an agent of its training views; "
                     "the threads left over recognise within a fold")
        ->capture_default_str();
    crossval
        ->add_option("--split", o->split, "view (the paper) or instance (whole objects held out)")
        ->capture_default_str();
    SetExample(*crossval,
               "oe3d evaluate crossval restaurant20 --methods bow,hybrid --split instance "
               "--folds 5 --specific-neighbours 3 --out cv.json");
    auto* open = app.add_subcommand("open-ended", "the simulated-teacher protocol (Table III)");
    AddCommon(*open, *o);
    open->add_option("--runs", o->runs, "number of runs")->capture_default_str();
    open->add_option("--first-run", o->first_run,
                     "index of the first run (a shard of a larger set: runs first-run .. "
                     "first-run + runs - 1)")
        ->capture_default_str();
    open->add_option("--tau", o->teacher.tau, "protocol threshold")->capture_default_str();
    open->add_option("--break-questions", o->teacher.break_questions,
                     "questions after the 3n window before the break-point")
        ->capture_default_str();
    SetExample(*open,
               "oe3d evaluate open-ended restaurant20 --method bow --runs 10 --seed 1 "
               "--out open_ended_bow.json");
    return
        [o, crossval]() { return crossval->parsed() ? RunCrossval(*o) : RunOpenEndedCommand(*o); };
}

}  // namespace

OE3D_COMMAND("evaluate", "cross-validation and the open-ended protocol on a dataset",
             SetupEvaluate);

}  // namespace oe3d::cli
