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
    bool json = false;
    evaluation::ReportOptions report;
};

int RunReport(const ReportCommandOptions& o) {
    std::vector<nlohmann::json> results;
    for (const auto& file : o.files) {
        for (auto& r : evaluation::ReadResultFile(file)) results.push_back(std::move(r));
    }
    const auto index = evaluation::MakeReport(results, o.out, o.report);
    if (o.json) {
        std::printf("%s\n", nlohmann::json({{"results", results.size()}, {"index", index.string()}})
                                .dump(2)
                                .c_str());
    } else {
        std::printf("report of %zu results: %s\n", results.size(), index.c_str());
    }
    return 0;
}

std::function<int()> SetupReport(CLI::App& app) {
    auto o = std::make_shared<ReportCommandOptions>();
    app.add_option("RESULT", o->files,
                   "result JSON files (oe3d evaluate --out; older one-result files too)")
        ->required();
    app.add_option("--out", o->out, "output folder (index.html, SVG and PNG charts)")->required();
    app.add_option("--gnuplot", o->report.gnuplot, "the gnuplot program")->capture_default_str();
    app.add_option("--run", o->report.run, "which open-ended run's curve to draw")
        ->capture_default_str();
    app.add_flag("--json", o->json, "print the index file and result count as JSON on stdout");
    SetExample(app, "oe3d report cv.json open_ended_bow.json open_ended_hybrid.json --out report/");
    return [o]() { return RunReport(*o); };
}

}  // namespace

OE3D_COMMAND("report", "charts and an HTML page from evaluation results", SetupReport);

}  // namespace oe3d::cli
