#include "oe3d/evaluation/results_json.h"

#include "oe3d/core/error.h"

namespace oe3d::evaluation {

using nlohmann::json;

namespace {

json MeanStdJson(const MeanStd& value) { return {{"mean", value.mean}, {"std", value.std}}; }

json ConfusionJson(const ConfusionMatrix& m) {
    json rows = json::array();
    for (int t = 0; t < m.categories(); ++t) {
        json row = json::array();
        for (int a = 0; a <= m.categories(); ++a) row.push_back(m.count(t, a));
        rows.push_back(row);
    }
    return rows;
}

}  // namespace

json ParamsJson(const learning::AgentParams& params) {
    // The feature fields as the agent's views were extracted: esf is on when the method or the
    // ESF channel reads it (AgentParams::Extraction), whatever `features.esf` was set to.
    learning::AgentParams recorded = params;
    recorded.features = params.Extraction();
    json fields = json::object();
    for (const auto& [name, value] : recorded.Fields()) fields[name] = value;
    return fields;
}

json ToJson(const CrossValResult& r) {
    json folds = json::array();
    for (const auto& f : r.folds) {
        folds.push_back({{"fold", f.fold},
                         {"accuracy", f.accuracy},
                         {"train_views", f.train_views},
                         {"test_views", f.test_views},
                         {"pool_views", f.pool_views},
                         {"pool_rows", f.pool_rows},
                         {"pool_seed", f.pool_seed},
                         {"seconds", f.seconds}});
    }
    json per_category = json::object();
    const auto per = r.confusion.PerCategoryAccuracy();
    for (std::size_t c = 0; c < r.categories.size(); ++c) per_category[r.categories[c]] = per[c];
    return {{"format_version", kResultFormatVersion},
            {"kind", "crossval"},
            {"method", r.params.method.method},
            {"params", ParamsJson(r.params)},
            {"protocol",
             {{"folds", r.cv.folds},
              {"seed", r.cv.seed},
              {"split", std::string(SplitKindName(r.cv.split))},
              {"pool_fraction", r.cv.pool_fraction},
              {"pool_max_rows", r.cv.pool_max_rows},
              {"pool_stream", kPoolStream},
              {"threads", r.cv.threads},
              {"parallel_folds", r.cv.parallel_folds}}},
            {"categories", r.categories},
            {"accuracy", MeanStdJson(r.accuracy)},
            {"overall_accuracy", r.confusion.Accuracy()},
            {"per_category_accuracy", per_category},
            {"confusion", ConfusionJson(r.confusion)},
            {"confusion_columns", "categories in order, then unknown"},
            {"folds", folds},
            {"fold_of_view", r.fold_of_view},
            {"seconds", r.seconds}};
}

json ToJson(const OpenEndedResult& r) {
    json runs = json::array();
    for (std::size_t i = 0; i < r.runs.size(); ++i) {
        const auto& run = r.runs[i];
        json accuracy = json::array(), known = json::array(), introductions = json::array();
        for (const auto& p : run.curve) {
            accuracy.push_back(p.accuracy);
            known.push_back(p.known);
        }
        for (const auto& intro : run.introductions) {
            introductions.push_back(
                {{"question", intro.question},
                 {"category", r.categories[static_cast<std::size_t>(intro.category)]}});
        }
        runs.push_back({{"run", run.run},
                        {"qci", run.qci},
                        {"alc", run.alc},
                        {"aic", run.aic},
                        {"gca", run.gca},
                        {"apa", run.apa},
                        {"end", std::string(EndReasonName(run.end))},
                        {"tau_accuracies", run.tau_accuracies},
                        {"introductions", introductions},
                        {"curve_accuracy", accuracy},
                        {"curve_known", known},
                        {"seconds", r.run_seconds[i]}});
    }
    const auto& s = r.summary;
    const auto& t = r.protocol.teacher;
    return {{"format_version", kResultFormatVersion},
            {"kind", "open-ended"},
            {"method", r.params.method.method},
            {"params", ParamsJson(r.params)},
            {"protocol",
             {{"runs", r.protocol.runs},
              {"first_run", r.protocol.first_run},
              {"seed", t.seed},
              {"tau", t.tau},
              {"intro_views", t.intro_views},
              {"window_factor", t.window_factor},
              {"break_questions", t.break_questions},
              {"pool_fraction", r.protocol.pool_fraction},
              {"pool_max_rows", r.protocol.pool_max_rows},
              {"pool_views", r.pool_views},
              {"pool_rows", r.pool_rows},
              {"pool_stream", kOpenEndedPoolStream},
              {"threads", r.protocol.threads}}},
            {"categories", r.categories},
            {"summary",
             {{"qci", MeanStdJson(s.qci)},
              {"alc", MeanStdJson(s.alc)},
              {"aic", MeanStdJson(s.aic)},
              {"gca", MeanStdJson(s.gca)},
              {"apa", MeanStdJson(s.apa)}}},
            {"runs", runs},
            {"seconds", r.seconds}};
}

json ResultFile(std::vector<json> results) {
    return {{"format_version", kResultFormatVersion}, {"results", std::move(results)}};
}

void WriteResultFile(const std::filesystem::path& file, std::vector<json> results) {
    WriteJson(file, ResultFile(std::move(results)));
}

std::vector<json> ReadResultFile(const std::filesystem::path& file) {
    return ResultObjects(ReadJson(file), file.string());
}

std::vector<json> ResultObjects(const json& value, const std::string& what) {
    std::vector<json> results;
    if (value.is_object() && value.contains("results")) {
        if (!value["results"].is_array()) {
            throw FormatError(what + ": \"results\" is not an array");
        }
        if (value.contains("format_version") &&
            value["format_version"] != json(kResultFormatVersion)) {
            throw FormatError(what + ": result file format version " +
                              value["format_version"].dump() + ", this build reads " +
                              std::to_string(kResultFormatVersion));
        }
        for (const auto& r : value["results"]) results.push_back(r);
        if (results.empty()) throw FormatError(what + ": no results");
    } else {
        results.push_back(value);
    }
    for (const auto& r : results) {
        if (!r.is_object() || !r.contains("kind") || !r["kind"].is_string()) {
            throw FormatError(what + ": a result without a \"kind\"");
        }
        const json version = r.contains("format_version") ? r["format_version"] : json(nullptr);
        if (version != json(kResultFormatVersion)) {
            throw FormatError(what + ": result format version " + version.dump() +
                              ", this build reads " + std::to_string(kResultFormatVersion));
        }
    }
    return results;
}

}  // namespace oe3d::evaluation
