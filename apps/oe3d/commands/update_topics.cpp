// oe3d update-topics MEMORY: re-learns the shared topics from every stored instance.
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

int RunUpdateTopics(const MemoryOptions& options) {
    auto memory = memory::Memory::Open(options.memory, memory::Mode::kWrite, options.Timeout());
    Progress progress("updating topics", 1);
    memory.UpdateTopics();
    progress.Done();
    const auto info = memory.Info();
    if (options.json) {
        PrintJson({{"method", info.method}, {"instances", info.instances}, {"updated", true}});
    } else {
        std::printf("updated the topics of %s (%s, %d instances)\n", options.memory.c_str(),
                    info.method.c_str(), info.instances);
    }
    return 0;
}

std::function<int()> SetupUpdateTopics(CLI::App& app) {
    auto options = std::make_shared<MemoryOptions>();
    AddMemoryOptions(app, *options);
    SetExample(app, "oe3d update-topics kitchen.oe3d");
    return [options] { return RunUpdateTopics(*options); };
}

}  // namespace

OE3D_COMMAND("update-topics", "Re-learn the shared topics from every stored instance",
             SetupUpdateTopics);

}  // namespace oe3d::cli
