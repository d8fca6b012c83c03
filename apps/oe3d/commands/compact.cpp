// oe3d compact MEMORY: rewrites the memory file with each table's pages together (docs/memory.md).
#include <chrono>
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

int RunCompact(const MemoryOptions& options) {
    auto memory = memory::Memory::Open(options.memory, memory::Mode::kWrite, options.Timeout());
    const auto start = std::chrono::steady_clock::now();
    Progress progress("compacting", 1);
    const auto result = memory.Compact();
    progress.Done();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.json) {
        PrintJson({{"memory", options.memory},
                   {"bytes_before", result.bytes_before},
                   {"bytes_after", result.bytes_after},
                   {"seconds", seconds}});
    } else {
        std::printf("compacted %s: %.1f MB -> %.1f MB in %.1f s\n", options.memory.c_str(),
                    static_cast<double>(result.bytes_before) / 1048576.0,
                    static_cast<double>(result.bytes_after) / 1048576.0, seconds);
    }
    return 0;
}

std::function<int()> SetupCompact(CLI::App& app) {
    auto options = std::make_shared<MemoryOptions>();
    AddMemoryOptions(app, *options);
    SetExample(app, "oe3d compact kitchen.oe3d");
    return [options] { return RunCompact(*options); };
}

}  // namespace

OE3D_COMMAND("compact",
             "Rewrite the memory file with its parts together (faster reads after many teaches)",
             SetupCompact);

}  // namespace oe3d::cli
