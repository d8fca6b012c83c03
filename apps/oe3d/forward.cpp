// oe3d's drawing commands (drawing_commands.h): listed by `oe3d --help` like any other, and run
// by oe3d-full, found beside this program, with the same arguments.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "command.h"
#include "drawing_commands.h"

namespace oe3d::cli {
namespace {

std::function<int()> ForwardedSetup(CLI::App& app) {
    // Never run: main hands the command to oe3d-full before parsing. Its options are
    // oe3d-full's (`oe3d scene --help` is forwarded too).
    app.allow_extras();
    return [] { return 70; };
}

const Registrar kScene(kSceneCommand.name, kSceneCommand.description, ForwardedSetup);
const Registrar kServe(kServeCommand.name, kServeCommand.description, ForwardedSetup);

}  // namespace

bool IsDrawingCommand(const std::string& name) {
    for (const auto& command : kDrawingCommands) {
        if (name == command.name) return true;
    }
    return false;
}

int RunInFullProgram(char** argv) {
    std::error_code error;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
    const std::filesystem::path full =
        (error ? std::filesystem::path(argv[0]).parent_path() : self.parent_path()) / kFullProgram;
    const std::string path = full.string();
    ::execv(path.c_str(), argv);  // argv[0] kept: usage lines name the program the user ran
    const int code = errno;
    std::fprintf(stderr, "oe3d: %s: the `%s` command runs this program, which cannot start: %s\n",
                 path.c_str(), argv[1], std::strerror(code));
    return 1;
}

}  // namespace oe3d::cli
