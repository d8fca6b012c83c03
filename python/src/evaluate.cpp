// oe3d.evaluate: the paper's two evaluations (evaluation::CrossValidate, RunOpenEnded), their
// results as the same dictionaries `oe3d evaluate ... --out FILE` writes (the evaluation's own
// result writer, evaluation::ToJson and ResultFile).
#include <algorithm>
#include <chrono>
#include <map>
#include <span>

#include "bindings.h"
#include "oe3d/core/error.h"
#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/evaluation/dataset_views.h"
#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/evaluation/open_ended.h"
#include "oe3d/evaluation/results_json.h"
#include "oe3d/io/dataset.h"

namespace oe3d::python {
namespace {

using namespace pybind11::literals;

// The evaluation's keywords take the agent's fields but method (an argument), seed (the
// evaluation's seed seeds the methods too) and threads (the evaluation's), as the command line.
std::vector<std::string> EvaluationFieldNames() {
    std::vector<std::string> names;
    for (const auto& name : AgentFieldNames()) {
        if (name != "method" && name != "seed" && name != "threads") names.push_back(name);
    }
    return names;
}

std::vector<std::string> Methods(py::handle method) {
    std::vector<std::string> methods;
    if (py::isinstance<py::str>(method)) {
        methods.push_back(method.cast<std::string>());
    } else {
        for (const py::handle m : method) methods.push_back(py::str(m).cast<std::string>());
    }
    if (methods.empty()) throw InvalidArgument("method: no method named");
    return methods;
}

// A dataset given from Python: a folder (listed by io::LoadDataset, features through the
// feature cache) or a mapping {category: views} (described here; no instances).
struct PendingData {
    std::optional<std::filesystem::path> root;
    std::filesystem::path cache_dir;  // empty = no cache
    std::vector<std::string> names;   // mapping: sorted category names
    std::vector<int> category;        // mapping: per view
    PendingViews views;               // mapping
};

PendingData InspectData(py::handle data, py::handle cache) {
    PendingData pending;
    if (IsPath(data)) {
        pending.root = ToPath(data);
        if (cache.is_none() || (py::isinstance<py::bool_>(cache) && cache.cast<bool>())) {
            pending.cache_dir = evaluation::DefaultCacheDir();
        } else if (!py::isinstance<py::bool_>(cache)) {
            pending.cache_dir = ToPath(cache);
        }
        return pending;
    }
    if (!py::hasattr(data, "items")) {
        throw py::type_error("data: expected a dataset folder or a mapping {category: views}");
    }
    std::map<std::string, py::object> by_name;  // sorted: LabelledSet's categories are
    for (const auto& item : data.attr("items")()) {
        const auto pair = item.cast<py::tuple>();
        by_name[py::str(pair[0]).cast<std::string>()] = pair[1];
    }
    for (const auto& [name, views] : by_name) {
        const int c = static_cast<int>(pending.names.size());
        pending.names.push_back(name);
        const PendingViews some = InspectViews(views);
        for (const auto& view : some.views) {
            pending.views.views.push_back(view);
            pending.category.push_back(c);
        }
        for (const py::handle kept : some.keep_alive) pending.views.keep_alive.append(kept);
    }
    return pending;
}

struct Data {
    std::string dataset;
    evaluation::LabelledSet set;
    std::vector<features::ViewFeatures> features;
    evaluation::CacheStats cache;
    double seconds = 0.0;
};

// Without the GIL.
Data LoadData(const PendingData& pending, const features::FeatureParams& params, int threads) {
    const auto start = std::chrono::steady_clock::now();
    Data data;
    if (pending.root) {
        data.dataset = pending.root->string();
        data.set = evaluation::FromDataset(io::LoadDataset(*pending.root));
        data.features = evaluation::LoadFeatures(data.set.files, params, pending.cache_dir, threads,
                                                 evaluation::PipelineFeatures(params), &data.cache);
    } else {
        data.dataset = "<python>";
        data.set.category_names = pending.names;
        data.set.category = pending.category;
        data.set.instance.assign(pending.category.size(), evaluation::kNoInstance);
        data.set.Validate("data");
        data.features = RealizeAll(pending.views, params, threads);
        data.cache.computed = static_cast<int>(data.features.size());
    }
    data.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return data;
}

// What the command line adds to each result object (oe3d evaluate).
nlohmann::json DataJson(const Data& data) {
    return {{"dataset", data.dataset},
            {"views", data.set.size()},
            {"features",
             {{"seconds", data.seconds},
              {"cache_hits", data.cache.hits},
              {"computed", data.cache.computed}}},
            // The command line's --skip-bad-views; from Python a bad view is an error.
            {"skipped_views", nlohmann::json::array()}};
}

// A Python callable as the evaluations' progress callback: called from their worker threads
// (one call at a time) with the GIL taken; its exceptions are reported as unraisable and
// ignored, as the library ignores a callback's exceptions.
evaluation::ProgressCallback Progress(py::handle callable) {
    if (callable.is_none()) return {};
    auto function = std::make_shared<py::object>(py::reinterpret_borrow<py::object>(callable));
    return [function](const evaluation::ProgressStep& step) {
        py::gil_scoped_acquire acquire;
        try {
            (*function)(py::dict(
                "unit"_a = std::string(step.unit), "index"_a = step.index, "done"_a = step.done,
                "total"_a = step.total, "elapsed_seconds"_a = step.elapsed_seconds,
                "remaining_seconds"_a = step.remaining_seconds, "score"_a = step.score));
        } catch (py::error_already_set& error) {
            error.discard_as_unraisable("oe3d.evaluate progress callback");
        }
    };
}

std::vector<learning::AgentParams> MethodParams(const std::vector<std::string>& methods,
                                                std::uint64_t seed, const py::kwargs& kwargs,
                                                const char* function) {
    const auto base = ApplyParams({}, kwargs, EvaluationFieldNames(), function);
    std::vector<learning::AgentParams> params;
    for (const auto& method : methods) {
        auto one = base;
        one.method.method = method;
        one.method.seed = seed;
        one.Validate();
        params.push_back(std::move(one));
    }
    return params;
}

// Loads the data once for every method (the GIL released), evaluates each with evaluate(data,
// params) and returns the result file as the CLI writes it, every result with its data fields
// and the total time since start.
template <typename Evaluate>
py::object EvaluateEach(const PendingData& pending, std::span<const learning::AgentParams> params,
                        int threads, std::chrono::steady_clock::time_point start,
                        Evaluate evaluate) {
    nlohmann::json file;
    {
        py::gil_scoped_release release;
        const Data loaded = LoadData(pending, learning::Extraction(params), threads);
        std::vector<nlohmann::json> results;
        for (const auto& one : params) {
            nlohmann::json json = evaluate(loaded, one);
            json.update(DataJson(loaded));
            results.push_back(std::move(json));
        }
        const double total =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        for (auto& r : results) r["total_seconds"] = total;
        file = evaluation::ResultFile(std::move(results));
    }
    return JsonToPython(file);
}

const char* const kDataDoc = R"doc(
data: a dataset folder (<category>/<view>.pcd, instances from instances.tsv or the second-level
folders, as `oe3d dataset info` reads it), whose features go through the feature cache (cache:
None = $XDG_CACHE_HOME/oe3d/features, False = none, or a folder); or a mapping
{category: [views]} of views given from Python (oe3d.Cloud, arrays, open3d clouds, paths,
oe3d.Features), which has no instances. method: a method's name or a list of names, run on the
same folds or runs.
)doc";

}  // namespace

void BindEvaluate(py::module_& m) {
    py::module_ evaluate = m.def_submodule(
        "evaluate", "The paper's evaluations: crossval (Table II) and open_ended (Table III).");
    const auto names = EvaluationFieldNames();
    const evaluation::CrossValParams cv_defaults;
    const evaluation::OpenEndedParams oe_defaults;

    const std::string crossval_doc = std::string(R"doc(
Seeded stratified k-fold cross-validation (evaluation::CrossValidate), as
`oe3d evaluate crossval DATASET --out FILE`: returns the same dictionary that command writes,
{"format_version": 1, "results": [one object per method]}, each with kind "crossval", the
method, every parameter and seed, per-fold accuracies and confusion matrices, and the mean and
standard deviation of accuracy ("accuracy": {"mean", "std"}).
)doc") + kDataDoc +
                                     R"doc(
split: "view" (the paper) or "instance" (whole objects held out). seed seeds the folds, the
pools and the methods. threads: folds in parallel (0 = every core); the GIL is released while
it runs. progress: None or a callable given {unit, index, done, total, elapsed_seconds,
remaining_seconds, score} after each fold. Agent parameters by keyword, with their defaults:

)doc" + ParamsDoc(names);
    evaluate.def(
        "crossval",
        [](py::handle data, py::handle method, int folds, std::uint64_t seed,
           const std::string& split, double pool_fraction, int threads, py::handle cache,
           py::handle progress, py::kwargs kwargs) {
            const auto start = std::chrono::steady_clock::now();
            const auto methods = Methods(method);
            evaluation::CrossValParams cv;
            cv.folds = folds;
            cv.seed = seed;
            cv.split = evaluation::ParseSplitKind(split);
            cv.pool_fraction = pool_fraction;
            cv.threads = threads;
            cv.Validate();
            const auto params = MethodParams(methods, seed, kwargs, "crossval");
            const PendingData pending = InspectData(data, cache);
            cv.progress = Progress(progress);
            return EvaluateEach(
                pending, params, threads, start, [&](const Data& loaded, const auto& one) {
                    return evaluation::ToJson(
                        evaluation::CrossValidate(loaded.set, loaded.features, one, cv));
                });
        },
        "data"_a, "method"_a = learning::AgentParams{}.method.method, py::kw_only(),
        "folds"_a = cv_defaults.folds, "seed"_a = cv_defaults.seed,
        "split"_a = std::string(SplitKindName(cv_defaults.split)),
        "pool_fraction"_a = cv_defaults.pool_fraction, "threads"_a = cv_defaults.threads,
        "cache"_a = py::none(), "progress"_a = py::none(), crossval_doc.c_str());

    const std::string open_doc = std::string(R"doc(
The open-ended simulated-teacher protocol (evaluation::RunOpenEnded), as
`oe3d evaluate open-ended DATASET --out FILE`: returns the same dictionary that command writes,
{"format_version": 1, "results": [one object per method]}, each with kind "open-ended", every
parameter, each run's QCI, ALC, AIC, GCA, APA and curve, and their summaries.
)doc") + kDataDoc +
                                 R"doc(
tau, intro_views, window_factor, break_questions: the teacher's parameters
(evaluation::TeacherParams); seed seeds the runs, the pool and the methods. threads: runs in
parallel (0 = every core); the GIL is released while it runs. progress: as for crossval, after
each run. Agent parameters by keyword, with their defaults:

)doc" + ParamsDoc(names);
    evaluate.def(
        "open_ended",
        [](py::handle data, py::handle method, int runs, std::uint64_t seed, double tau,
           int intro_views, int window_factor, int break_questions, double pool_fraction,
           int threads, py::handle cache, py::handle progress, py::kwargs kwargs) {
            const auto start = std::chrono::steady_clock::now();
            const auto methods = Methods(method);
            evaluation::OpenEndedParams protocol;
            protocol.runs = runs;
            protocol.teacher.tau = tau;
            protocol.teacher.intro_views = intro_views;
            protocol.teacher.window_factor = window_factor;
            protocol.teacher.break_questions = break_questions;
            protocol.teacher.seed = seed;
            protocol.pool_fraction = pool_fraction;
            protocol.threads = threads;
            protocol.Validate();
            const auto params = MethodParams(methods, seed, kwargs, "open_ended");
            const PendingData pending = InspectData(data, cache);
            protocol.progress = Progress(progress);
            return EvaluateEach(
                pending, params, threads, start, [&](const Data& loaded, const auto& one) {
                    return evaluation::ToJson(
                        evaluation::RunOpenEnded(loaded.set, loaded.features, one, protocol));
                });
        },
        "data"_a, "method"_a = learning::AgentParams{}.method.method, py::kw_only(),
        "runs"_a = oe_defaults.runs, "seed"_a = oe_defaults.teacher.seed,
        "tau"_a = oe_defaults.teacher.tau, "intro_views"_a = oe_defaults.teacher.intro_views,
        "window_factor"_a = oe_defaults.teacher.window_factor,
        "break_questions"_a = oe_defaults.teacher.break_questions,
        "pool_fraction"_a = oe_defaults.pool_fraction, "threads"_a = oe_defaults.threads,
        "cache"_a = py::none(), "progress"_a = py::none(), open_doc.c_str());
}

}  // namespace oe3d::python
