// oe3d sweep-summary DIR: Table I's form of a sweep folder: the mean accuracy per value of each
// swept parameter, and the best configuration.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "oe3d/evaluation/sweep.h"

namespace oe3d::cli {
namespace {

int RunSweepSummary(const std::string& dir, const std::string& metric, bool json) {
    const auto summary = evaluation::SummarizeSweep(dir, metric);
    if (json) {
        nlohmann::json parameters = nlohmann::json::object();
        for (const auto& [name, values] : summary.parameters) {
            nlohmann::json rows = nlohmann::json::array();
            for (const auto& v : values) {
                rows.push_back({{"value", v.value}, {"mean", v.mean}, {"configs", v.configs}});
            }
            parameters[name] = std::move(rows);
        }
        nlohmann::json failures = nlohmann::json::array();
        for (const auto& f : summary.failures) {
            failures.push_back({{"hash", f.hash}, {"config", f.config}, {"error", f.error}});
        }
        std::printf("%s\n", nlohmann::json({{"dir", dir},
                                            {"metric", metric},
                                            {"configs", summary.configs},
                                            {"parameters", parameters},
                                            {"best", summary.best},
                                            {"best_config", summary.best_config},
                                            {"failed", summary.failures.size()},
                                            {"failures", failures}})
                                .dump(2)
                                .c_str());
        return 0;
    }
    std::printf("%zu configurations in %s; mean of %s per value (%%)\n", summary.configs,
                dir.c_str(), metric.c_str());
    for (const auto& [name, values] : summary.parameters) {
        std::printf("%-18s", name.c_str());
        for (const auto& v : values) {
            const std::string text =
                v.value.is_string() ? v.value.get<std::string>() : v.value.dump();
            std::printf("  %s: %.1f (%zu)", text.c_str(), 100.0 * v.mean, v.configs);
        }
        std::printf("\n");
    }
    std::printf("best %.4f: %s\n", summary.best, summary.best_config.dump().c_str());
    // Failed configurations (a <hash>.failed.json without a finished <hash>.json): run the
    // sweep again to retry them.
    std::printf("%zu failed configurations\n", summary.failures.size());
    for (const auto& f : summary.failures) {
        std::printf("failed %s: %s: %s\n", f.hash.c_str(), f.config.dump().c_str(),
                    f.error.c_str());
    }
    return 0;
}

std::function<int()> SetupSweepSummary(CLI::App& app) {
    auto dir = std::make_shared<std::string>();
    auto metric = std::make_shared<std::string>("/accuracy/mean");
    auto json = std::make_shared<bool>(false);
    app.add_option("DIR", *dir, "the sweep's --out folder")->required();
    app.add_option("--metric", *metric, "JSON pointer into each result")->capture_default_str();
    app.add_flag("--json", *json, "print the summary as JSON on stdout");
    SetExample(app, "oe3d sweep-summary experiments/results/sweep_paper_table1 --json");
    return [dir, metric, json]() { return RunSweepSummary(*dir, *metric, *json); };
}

}  // namespace

OE3D_COMMAND("sweep-summary", "Table I from a sweep folder: mean accuracy per parameter value",
             SetupSweepSummary);

}  // namespace oe3d::cli
