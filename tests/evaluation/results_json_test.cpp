// Result files: what ToJson records of a cross-validation and an open-ended result, the one
// file shape WriteResultFile writes, and the readers taking it and the older shapes.
#include "oe3d/evaluation/results_json.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "oe3d/core/error.h"
#include "synthetic_set.h"
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

using nlohmann::json;
using testing::MakeSyntheticSet;
using testing::SmallParams;

CrossValResult SmallCrossval() {
    const auto data = MakeSyntheticSet(3, 2, 4);
    CrossValParams cv;
    cv.folds = 3;
    cv.seed = 5;
    cv.threads = 2;
    auto params = SmallParams("bow");
    params.colour_weight = 0.25;
    return CrossValidate(data.set, data.features, params, cv);
}

void WriteText(const std::filesystem::path& file, const std::string& text) {
    std::ofstream(file) << text;
}

TEST(ResultsJson, CrossvalRecordsEveryParameterTheProtocolAndEveryFold) {
    const auto result = SmallCrossval();
    const json j = ToJson(result);
    EXPECT_EQ(j["format_version"], kResultFormatVersion);
    EXPECT_EQ(j["kind"], "crossval");
    EXPECT_EQ(j["method"], "bow");
    // Every agent parameter, under its field name, as text.
    for (const auto& [name, value] : result.params.Fields()) {
        ASSERT_TRUE(j["params"].contains(name)) << name;
        EXPECT_EQ(j["params"][name], value) << name;
    }
    EXPECT_EQ(j["params"]["colour_weight"], "0.25");
    EXPECT_EQ(j["protocol"]["seed"], 5);
    EXPECT_EQ(j["protocol"]["folds"], 3);
    EXPECT_EQ(j["protocol"]["split"], "view");
    EXPECT_EQ(j["accuracy"]["mean"].get<double>(), result.accuracy.mean);
    EXPECT_EQ(j["accuracy"]["std"].get<double>(), result.accuracy.std);
    EXPECT_EQ(j["overall_accuracy"].get<double>(), result.confusion.Accuracy());
    ASSERT_EQ(j["folds"].size(), 3u);
    for (std::size_t f = 0; f < 3; ++f) {
        EXPECT_EQ(j["folds"][f]["accuracy"].get<double>(), result.folds[f].accuracy);
        EXPECT_EQ(j["folds"][f]["pool_seed"].get<std::uint64_t>(), result.folds[f].pool_seed);
    }
    EXPECT_EQ(j["fold_of_view"].get<std::vector<int>>(), result.fold_of_view);
    // Confusion: one row per category, one column per category and one for unknown.
    ASSERT_EQ(j["confusion"].size(), 3u);
    std::int64_t total = 0;
    for (int t = 0; t < 3; ++t) {
        ASSERT_EQ(j["confusion"][t].size(), 4u);
        for (int a = 0; a <= 3; ++a) {
            EXPECT_EQ(j["confusion"][t][a].get<std::int64_t>(), result.confusion.count(t, a));
            total += j["confusion"][t][a].get<std::int64_t>();
        }
    }
    EXPECT_EQ(total, 24);
    EXPECT_EQ(j["per_category_accuracy"].size(), 3u);
}

// params.esf records what the views were extracted with (AgentParams::Extraction): on for
// method esf and for esf_weight > 0 even when features.esf was left false, as the CLI leaves it.
TEST(ResultsJson, ParamsRecordEsfAsExtracted) {
    auto params = SmallParams("bow");
    ASSERT_FALSE(params.features.esf);
    EXPECT_EQ(ParamsJson(params)["esf"], "false");
    params.esf_weight = 1.0;
    EXPECT_EQ(ParamsJson(params)["esf"], "true");
    EXPECT_EQ(ParamsJson(params)["esf_weight"], "1");
    EXPECT_EQ(ParamsJson(SmallParams("esf"))["esf"], "true");
    // The other fields are Fields()'s, unchanged.
    const json recorded = ParamsJson(params);
    for (const auto& [name, value] : params.Fields()) {
        if (name != "esf") {
            EXPECT_EQ(recorded[name], value) << name;
        }
    }
    // The result objects take it from there.
    auto result = SmallCrossval();
    result.params.esf_weight = 0.5;
    EXPECT_EQ(ToJson(result)["params"]["esf"], "true");
    result.params.esf_weight = 0.0;
    result.params.method.method = "esf";
    EXPECT_EQ(ToJson(result)["params"]["esf"], "true");
}

TEST(ResultsJson, OpenEndedRecordsTheTeacherAndEveryRun) {
    const auto data = MakeSyntheticSet(3, 2, 5);
    OpenEndedParams protocol;
    protocol.runs = 2;
    protocol.teacher.seed = 9;
    const auto result = RunOpenEnded(data.set, data.features, SmallParams("race"), protocol);
    const json j = ToJson(result);
    EXPECT_EQ(j["kind"], "open-ended");
    EXPECT_EQ(j["method"], "race");
    EXPECT_EQ(j["protocol"]["seed"], 9);
    EXPECT_EQ(j["protocol"]["runs"], 2);
    EXPECT_EQ(j["protocol"]["tau"].get<double>(), protocol.teacher.tau);
    ASSERT_EQ(j["runs"].size(), 2u);
    for (std::size_t r = 0; r < 2; ++r) {
        EXPECT_EQ(j["runs"][r]["qci"], result.runs[r].qci);
        EXPECT_EQ(j["runs"][r]["alc"], result.runs[r].alc);
        EXPECT_EQ(j["runs"][r]["curve_accuracy"].size(), result.runs[r].curve.size());
        EXPECT_EQ(j["runs"][r]["introductions"].size(), result.runs[r].introductions.size());
    }
    EXPECT_EQ(j["summary"]["gca"]["mean"].get<double>(), result.summary.gca.mean);
}

TEST(ResultsJson, WrittenFilesReadBackUnchangedOneResultOrMany) {
    oe3d::testing::TempDir dir;
    const json one = ToJson(SmallCrossval());
    // One method: the same {"format_version", "results": [...]} shape as several.
    WriteResultFile(dir / "one.json", {one});
    const json file = ReadJson(dir / "one.json");
    EXPECT_EQ(file["format_version"], kResultFormatVersion);
    ASSERT_TRUE(file["results"].is_array());
    const auto back = ReadResultFile(dir / "one.json");
    ASSERT_EQ(back.size(), 1u);
    EXPECT_EQ(back[0], one);  // every number bit for bit (nlohmann prints doubles round-trip)

    json other = one;
    other["method"] = "hybrid";
    WriteResultFile(dir / "two.json", {one, other});
    const auto two = ReadResultFile(dir / "two.json");
    ASSERT_EQ(two.size(), 2u);
    EXPECT_EQ(two[0], one);
    EXPECT_EQ(two[1], other);
}

TEST(ResultsJson, OlderFilesStillRead) {
    oe3d::testing::TempDir dir;
    const json one = ToJson(SmallCrossval());
    // Before one shape for all: a bare result object for one method.
    WriteJson(dir / "bare.json", one);
    const auto bare = ReadResultFile(dir / "bare.json");
    ASSERT_EQ(bare.size(), 1u);
    EXPECT_EQ(bare[0], one);
    // ... and {"results": [...]}, with or without the file's format_version.
    WriteJson(dir / "wrapped.json", json{{"results", {one, one}}});
    EXPECT_EQ(ReadResultFile(dir / "wrapped.json").size(), 2u);
}

TEST(ResultsJson, StoredResultFilesOfBothShapesRead) {
    const auto source = std::getenv("OE3D_SOURCE_DIR");
    if (!source) GTEST_SKIP() << "OE3D_SOURCE_DIR not set";
    const std::filesystem::path results = std::filesystem::path(source) / "experiments/results";
    std::size_t bare = 0, wrapped = 0;
    for (const auto& entry : std::filesystem::directory_iterator(results)) {
        // The evaluation's result files (scene_*.json are `oe3d scene evaluate`'s and
        // sweep_*.json `oe3d sweep-summary`'s, other shapes).
        const std::string name = entry.path().filename().string();
        if (entry.path().extension() != ".json" || name.rfind("scene", 0) == 0 ||
            name.rfind("sweep", 0) == 0) {
            continue;
        }
        const json value = ReadJson(entry.path());
        (value.contains("results") ? wrapped : bare) += 1;
        const auto read = ReadResultFile(entry.path());
        ASSERT_FALSE(read.empty()) << entry.path();
        for (const auto& r : read) {
            EXPECT_TRUE(r["kind"] == "crossval" || r["kind"] == "open-ended") << entry.path();
            EXPECT_TRUE(r.contains("params")) << entry.path();
        }
    }
    EXPECT_GT(wrapped, 0u);
    EXPECT_GT(bare, 0u);  // old_nnscale_*_soft3_*.json keeps the old one-result shape
}

TEST(ResultsJson, BadFilesAreFormatErrorsNamingTheFile) {
    oe3d::testing::TempDir dir;
    const json one = ToJson(SmallCrossval());
    const auto expect_format_error = [&](const std::string& name, const std::string& text,
                                         const std::string& needle) {
        SCOPED_TRACE(name);
        WriteText(dir / name, text);
        try {
            ReadResultFile(dir / name);
            ADD_FAILURE() << "no error";
        } catch (const FormatError& error) {
            const std::string what = error.what();
            EXPECT_NE(what.find(name), std::string::npos) << what;
            EXPECT_NE(what.find(needle), std::string::npos) << what;
        }
    };
    expect_format_error("not_json.json", "{ this is not", "JSON");
    expect_format_error("no_kind.json", R"({"format_version": 1, "method": "bow"})", "kind");
    json future = one;
    future["format_version"] = 2;
    expect_format_error("future.json", future.dump(), "version 2");
    json text_version = one;
    text_version["format_version"] = "1";
    expect_format_error("text_version.json", text_version.dump(), "version");
    expect_format_error("results_object.json", R"({"results": {"kind": "crossval"}})",
                        "not an array");
    expect_format_error("no_results.json", R"({"format_version": 1, "results": []})", "no results");
    expect_format_error("future_file.json", json{{"format_version", 2}, {"results", {one}}}.dump(),
                        "version 2");
    EXPECT_THROW(ReadResultFile(dir / "missing.json"), IoError);
}

}  // namespace
}  // namespace oe3d::evaluation
