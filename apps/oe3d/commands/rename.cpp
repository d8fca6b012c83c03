// oe3d rename MEMORY OLD NEW: renames a category.
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

struct RenameOptions {
    MemoryOptions common;
    std::string old_name;
    std::string new_name;
};

int RunRename(const RenameOptions& options) {
    auto memory =
        memory::Memory::Open(options.common.memory, memory::Mode::kWrite, options.common.Timeout());
    memory.Rename(options.old_name, options.new_name);
    if (options.common.json) {
        PrintJson({{"old", options.old_name}, {"new", options.new_name}});
    } else {
        std::printf("renamed '%s' to '%s'\n", options.old_name.c_str(), options.new_name.c_str());
    }
    return 0;
}

std::function<int()> SetupRename(CLI::App& app) {
    auto options = std::make_shared<RenameOptions>();
    AddMemoryOptions(app, options->common);
    app.add_option("OLD", options->old_name, "The category's current name")->required();
    app.add_option("NEW", options->new_name, "Its new name")->required();
    SetExample(app, "oe3d rename kitchen.oe3d mug cup");
    return [options] { return RunRename(*options); };
}

}  // namespace

OE3D_COMMAND("rename", "Rename a category", SetupRename);

}  // namespace oe3d::cli
