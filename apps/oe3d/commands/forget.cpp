// oe3d forget MEMORY --category NAME: removes a category and its instances.
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

struct ForgetOptions {
    MemoryOptions common;
    std::string category;
};

int RunForget(const ForgetOptions& options) {
    auto memory =
        memory::Memory::Open(options.common.memory, memory::Mode::kWrite, options.common.Timeout());
    memory.Forget(options.category);
    if (options.common.json) {
        PrintJson({{"forgotten", options.category}});
    } else {
        std::printf("forgot '%s'\n", options.category.c_str());
    }
    return 0;
}

std::function<int()> SetupForget(CLI::App& app) {
    auto options = std::make_shared<ForgetOptions>();
    AddMemoryOptions(app, options->common);
    app.add_option("--category", options->category, "The category to remove")->required();
    SetExample(app, "oe3d forget kitchen.oe3d --category mug");
    return [options] { return RunForget(*options); };
}

}  // namespace

OE3D_COMMAND("forget", "Remove a category and its instances from a memory", SetupForget);

}  // namespace oe3d::cli
