#include "oe3d/evaluation/report.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "oe3d/core/error.h"
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

using nlohmann::json;

TEST(Report, MissingGnuplotIsAClearIoError) {
    oe3d::testing::TempDir dir;
    EXPECT_THROW(RunGnuplot("/nonexistent/gnuplot", dir / "x.gp"), IoError);
}

TEST(Report, DrawsEveryChartAndThePage) {
    if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
    oe3d::testing::TempDir dir;
    const auto crossval = json::parse(R"({
        "format_version": 1, "kind": "crossval", "method": "bow",
        "protocol": {"split": "view", "folds": 2, "seed": 1},
        "categories": ["a", "b"], "accuracy": {"mean": 0.75, "std": 0.1},
        "overall_accuracy": 0.75, "per_category_accuracy": {"a": 1.0, "b": 0.5},
        "confusion": [[2, 0, 0], [1, 1, 0]]})");
    const auto open = json::parse(R"({
        "format_version": 1, "kind": "open-ended", "method": "hybrid",
        "summary": {"qci": {"mean": 3, "std": 0}, "alc": {"mean": 2, "std": 0},
                    "aic": {"mean": 3, "std": 0}, "gca": {"mean": 1, "std": 0},
                    "apa": {"mean": 1, "std": 0}},
        "runs": [{"end": "all-learned", "curve_accuracy": [1.0, 1.0, 1.0],
                  "curve_known": [1, 2, 2],
                  "introductions": [{"question": 0, "category": "a"},
                                    {"question": 1, "category": "b"}]}]})");
    const std::vector<json> results = {crossval, open};
    const auto index = MakeReport(results, dir.path());
    for (const char* stem : {"open_ended_accuracy", "open_ended_categories", "crossval_accuracy",
                             "per_category", "confusion_0"}) {
        for (const char* ext : {".svg", ".png"}) {
            const auto file = dir / (std::string(stem) + ext);
            ASSERT_TRUE(std::filesystem::exists(file)) << file;
            EXPECT_GT(std::filesystem::file_size(file), 500u) << file;
        }
    }
    EXPECT_TRUE(std::filesystem::exists(index));
    EXPECT_THROW(MakeReport(std::vector<json>{}, dir.path()), InvalidInput);
}

// A fresh machine's locale is C (ASCII): gnuplot, given a UTF-8 script, must still draw it
// without a word on standard error (it warned "iconv failed to convert degree sign").
TEST(Report, GnuplotIsQuietUnderTheCLocale) {
    if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
    oe3d::testing::TempDir dir;
    const auto script = dir / "chart.gp";
    std::ofstream(script) << "set encoding utf8\nset terminal svg\nset output \""
                          << (dir / "chart.svg").string()
                          << "\"\nset xlabel \"angle (°)\"\nplot x\nunset output\n";
    const char* saved = std::getenv("LC_ALL");
    const std::string previous = saved != nullptr ? saved : "";
    ::setenv("LC_ALL", "C", 1);
    ::testing::internal::CaptureStderr();  // fd 2, which gnuplot inherits
    RunGnuplot("gnuplot", script);
    const std::string said = ::testing::internal::GetCapturedStderr();
    if (saved != nullptr) {
        ::setenv("LC_ALL", previous.c_str(), 1);
    } else {
        ::unsetenv("LC_ALL");
    }
    EXPECT_EQ(said, "");
    EXPECT_GT(std::filesystem::file_size(dir / "chart.svg"), 500u);
}

}  // namespace
}  // namespace oe3d::evaluation
