// oe3d recognize MEMORY VIEW... [--json]: the best category of each view, its distance, the
// ranking of every known category.
#include <algorithm>
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

struct RecognizeOptions {
    MemoryOptions common;
    std::vector<std::string> views;
    int top = 3;
};

int RunRecognize(const RecognizeOptions& options) {
    if (options.top < 0) throw InvalidArgument("--top: must not be negative");
    auto memory =
        memory::Memory::Open(options.common.memory, memory::Mode::kRead, options.common.Timeout());
    const auto views = LoadViewsWhileReading(memory, options.views);
    nlohmann::json results = nlohmann::json::array();
    for (std::size_t i = 0; i < views.size(); ++i) {
        const auto recognition = memory.Recognize(views[i]);
        if (options.common.json) {
            auto result = ToJson(recognition);
            result["view"] = options.views[i];
            results.push_back(std::move(result));
            continue;
        }
        std::printf("%s: %s (distance %s)\n", options.views[i].c_str(),
                    recognition.category.c_str(), DistanceText(recognition.distance).c_str());
        const std::size_t shown =
            std::min(recognition.ranking.size(), static_cast<std::size_t>(options.top));
        for (std::size_t r = 0; r < shown; ++r) {
            std::printf("  %zu. %s %s\n", r + 1, recognition.ranking[r].category.c_str(),
                        DistanceText(recognition.ranking[r].distance).c_str());
        }
    }
    if (options.common.json) PrintJson({{"memory", options.common.memory}, {"results", results}});
    FinishNow(0);
}

std::function<int()> SetupRecognize(CLI::App& app) {
    auto options = std::make_shared<RecognizeOptions>();
    AddMemoryOptions(app, options->common);
    app.add_option("VIEW", options->views, "Object views (.pcd or .ply)")->required();
    app.add_option("--top", options->top, "Ranking entries shown per view (text output)")
        ->capture_default_str();
    SetExample(app, "oe3d recognize kitchen.oe3d views/unknown_1.pcd --json");
    return [options] { return RunRecognize(*options); };
}

}  // namespace

OE3D_COMMAND("recognize", "Recognize object views with a memory", SetupRecognize);

}  // namespace oe3d::cli
