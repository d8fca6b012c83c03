// oe3d teach MEMORY --category NAME VIEW...: teaches views as instances of a category.
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

struct TeachOptions {
    MemoryOptions common;
    std::string category;
    std::vector<std::string> views;
};

int RunTeach(const TeachOptions& options) {
    auto memory =
        memory::Memory::Open(options.common.memory, memory::Mode::kWrite, options.common.Timeout());
    // Every view is loaded and described before the one transaction that stores them (and the
    // memory read meanwhile: the transaction reads it again only if another process changed it).
    const auto views = LoadViewsWhileReading(memory, options.views);
    const auto result = memory.Teach(options.category, views, options.views);
    if (options.common.json) {
        PrintJson(ToJson(result));
    } else {
        std::printf("taught %zu view%s as '%s'%s: %d instances\n", views.size(),
                    views.size() == 1 ? "" : "s", result.category.c_str(),
                    result.created ? " (new category)" : "", result.category_instances);
    }
    FinishNow(0);
}

std::function<int()> SetupTeach(CLI::App& app) {
    auto options = std::make_shared<TeachOptions>();
    AddMemoryOptions(app, options->common);
    app.add_option("--category", options->category, "The category the views show")->required();
    app.add_option("VIEW", options->views, "Object views (.pcd or .ply)")->required();
    SetExample(app, "oe3d teach kitchen.oe3d --category mug views/mug_1.pcd views/mug_2.pcd");
    return [options] { return RunTeach(*options); };
}

}  // namespace

OE3D_COMMAND("teach", "Teach object views as instances of a category", SetupTeach);

}  // namespace oe3d::cli
