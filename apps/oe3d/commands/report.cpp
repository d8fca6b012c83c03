// oe3d report RESULT.json... --out DIR: charts (gnuplot, SVG and PNG) and an index.html.
#include <cstdio>
#include <memory>

#include "command.h"
#include "oe3d/evaluation/json_files.h"
#include "oe3d/evaluation/report.h"
#include "oe3d/evaluation/results_json.h"

namespace oe3d::cli {
namespace {

struct ReportCommandOptions {
    std::vector<std::string> files;
    std::string out;
    evaluation::ReportOptions report;
};

int RunReport(const ReportCommandOptions& o) {
    std::vector<nlohmann::json> results;
    for (const auto& file : o.files) {
        for (auto& r : evaluation::ResultObjects(evaluation::ReadJson(file), file)) {
            results.push_back(std::move(r));
        }
    }
    const auto index = evaluation::MakeReport(results, o.out, o.report);
    std::printf("report of %zu results: %s\n", results.size(), index.c_str());
    return 0;
}

std::function<int()> SetupReport(CLI::App& app) {
    auto o = std::make_shared<ReportCommandOptions>();
    app.add_option("RESULT", o->files, "result JSON files (oe3d evaluate --json)")->required();
    app.add_option("--out", o->out, "output folder")->required();
    app.add_option("--gnuplot", o->report.gnuplot, "the gnuplot program");
    app.add_option("--run", o->report.run, "which open-ended run's curve to draw");
    return [o]() { return RunReport(*o); };
}

}  // namespace

OE3D_COMMAND("report", "charts and an HTML page from evaluation results", SetupReport);

}  // namespace oe3d::cli
