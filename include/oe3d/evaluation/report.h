// Charts and an HTML page from result files (results_json.h), drawn by gnuplot run as a child
// process on a generated script, as SVG and PNG:
//   open_ended_accuracy   protocol accuracy against question number, introductions marked,
//                         one line per open-ended result (run `run` of each)
//   open_ended_categories known categories against question number
//   crossval_accuracy     mean accuracy (error bars: std over folds) per cross-validation result
//   per_category          per-category accuracy of every cross-validation result
//   confusion_<i>         the confusion matrix of cross-validation result i
// and index.html showing them with the tables of numbers.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

namespace oe3d::evaluation {

struct ReportOptions {
    std::string gnuplot = "gnuplot";  // program name or path
    int run = 0;                      // which open-ended run's curve to draw
};

// Writes everything into out_dir (created); returns the path of index.html. IoError when
// gnuplot cannot be started or fails (naming the script), InvalidInput when no result is given.
std::filesystem::path MakeReport(std::span<const nlohmann::json> results,
                                 const std::filesystem::path& out_dir,
                                 const ReportOptions& options = {});

// Runs `program script` with LC_ALL=C.UTF-8 (the scripts are UTF-8, whatever the machine's
// locale) and waits; IoError naming the script on any failure.
void RunGnuplot(const std::string& program, const std::filesystem::path& script);

}  // namespace oe3d::evaluation
