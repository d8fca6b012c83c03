// oe3d info MEMORY [--json]: the method, every parameter, sizes and times of a memory.
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

int RunInfo(const MemoryOptions& options) {
    auto memory = memory::Memory::Open(options.memory, memory::Mode::kRead, options.Timeout());
    const auto info = memory.Info();
    if (options.json) {
        nlohmann::json params = nlohmann::json::object();
        for (const auto& [name, value] : info.params) params[name] = value;
        PrintJson({{"memory", options.memory},
                   {"schema_version", info.schema_version},
                   {"method", info.method},
                   {"params", params},
                   {"categories", info.categories},
                   {"instances", info.instances},
                   {"file_bytes", info.file_bytes},
                   {"state_bytes", info.state_bytes},
                   {"caches_bytes", info.caches_bytes},
                   {"instance_bytes", info.instance_bytes},
                   {"generation", info.generation},
                   {"created", info.created},
                   {"modified", info.modified},
                   {"pool", info.pool}});
        return 0;
    }
    std::printf("memory      %s (schema %d)\n", options.memory.c_str(), info.schema_version);
    std::printf("method      %s\n", info.method.c_str());
    std::printf("categories  %d\n", info.categories);
    std::printf("instances   %d\n", info.instances);
    std::printf("file        %lld bytes (agent state %lld, caches %lld, instances %lld)\n",
                static_cast<long long>(info.file_bytes), static_cast<long long>(info.state_bytes),
                static_cast<long long>(info.caches_bytes),
                static_cast<long long>(info.instance_bytes));
    std::printf("created     %s\n", info.created.c_str());
    std::printf("modified    %s (%lld changes)\n", info.modified.c_str(),
                static_cast<long long>(info.generation));
    std::printf("pool        %s\n", info.pool.empty() ? "(none)" : info.pool.c_str());
    std::printf("parameters\n");
    for (const auto& [name, value] : info.params) {
        std::printf("  %-22s %s\n", name.c_str(), value.c_str());
    }
    return 0;
}

std::function<int()> SetupInfo(CLI::App& app) {
    auto options = std::make_shared<MemoryOptions>();
    AddMemoryOptions(app, *options);
    SetExample(app, "oe3d info kitchen.oe3d --json");
    return [options] { return RunInfo(*options); };
}

}  // namespace

OE3D_COMMAND("info", "Show a memory's method, parameters and sizes", SetupInfo);

}  // namespace oe3d::cli
