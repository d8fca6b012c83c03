// oe3d categories MEMORY [--json]: the known categories and their instance counts.
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

int RunCategories(const MemoryOptions& options) {
    auto memory = memory::Memory::Open(options.memory, memory::Mode::kRead, options.Timeout());
    const auto categories = memory.Categories();
    if (options.json) {
        nlohmann::json list = nlohmann::json::array();
        for (const auto& category : categories) {
            list.push_back({{"name", category.name}, {"instances", category.instances}});
        }
        PrintJson({{"memory", options.memory}, {"categories", list}});
    } else {
        for (const auto& category : categories) {
            std::printf("%s\t%d\n", category.name.c_str(), category.instances);
        }
    }
    return 0;
}

std::function<int()> SetupCategories(CLI::App& app) {
    auto options = std::make_shared<MemoryOptions>();
    AddMemoryOptions(app, *options);
    SetExample(app, "oe3d categories kitchen.oe3d");
    return [options] { return RunCategories(*options); };
}

}  // namespace

OE3D_COMMAND("categories", "List a memory's categories and their instance counts", SetupCategories);

}  // namespace oe3d::cli
