// oe3d and oe3d-full (apps/oe3d/drawing_commands.h): oe3d starts without the drawing and serving
// libraries, lists every command, hands `scene` and `serve` to oe3d-full beside it, and says
// which name is no command.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_runner.h"

namespace oe3d::testing {
namespace {

namespace fs = std::filesystem;

using Programs = Cli;

TEST_F(Programs, Oe3dLoadsNeitherCairoNorTheHttpServersLibraries) {
    // LD_TRACE_LOADED_OBJECTS makes the dynamic loader list what it would load, as ldd does.
    const fs::path listing = dir_ / "loaded";
    const std::string command = "LD_TRACE_LOADED_OBJECTS=1 " + Quote(OE3D_CLI_PATH) + " > " +
                                Quote(listing.string()) + " 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0);
    const std::string loaded = Slurp(listing);
    ASSERT_NE(loaded.find("libsqlite3"), std::string::npos) << loaded;
    for (const char* library : {"libcairo", "libssl", "libcrypto", "libX11", "libfreetype"}) {
        EXPECT_EQ(loaded.find(library), std::string::npos) << library << " in\n" << loaded;
    }
}

TEST_F(Programs, TheDrawingCommandsAreListedAndRunByOe3dFull) {
    const CliResult help = Run({"--help"});
    ASSERT_EQ(help.code, 0) << help.err;
    EXPECT_NE(help.out.find("scene"), std::string::npos) << help.out;
    EXPECT_NE(help.out.find("serve"), std::string::npos) << help.out;
    // Each with something only oe3d-full's command has: a sub-command, an option.
    for (const auto& [command, own] : {std::pair{"scene", "segment"}, {"serve", "--port"}}) {
        const CliResult forwarded = Run({command, "--help"});
        ASSERT_EQ(forwarded.code, 0) << command << ": " << forwarded.err;
        // oe3d-full's own help, under the name the user ran.
        EXPECT_NE(forwarded.out.find(own), std::string::npos) << forwarded.out;
        EXPECT_NE(forwarded.out.find(fs::path(OE3D_CLI_PATH).filename().string() + " " + command),
                  std::string::npos)
            << forwarded.out;
        const CliResult bad = Run({command, "--no-such-option"});
        EXPECT_EQ(bad.code, 2) << command << ": " << bad.err;
    }
}

TEST_F(Programs, WithoutOe3dFullTheDrawingCommandsAreAOneLineErrorNamingIt) {
    const fs::path alone = dir_ / "alone";
    fs::create_directories(alone);
    fs::copy_file(OE3D_CLI_PATH, alone / "oe3d");
    fs::permissions(alone / "oe3d", fs::perms::owner_all);
    const fs::path err = dir_ / "stderr";
    const std::string command = Quote((alone / "oe3d").string()) + " scene --help > /dev/null 2> " +
                                Quote(err.string()) + " < /dev/null";
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1);
    const std::string message = Slurp(err);
    EXPECT_EQ(message.find('\n'), message.size() - 1) << message;
    EXPECT_NE(message.find((alone / "oe3d-full").string()), std::string::npos) << message;
    EXPECT_NE(message.find("scene"), std::string::npos) << message;
    // The other commands do not need it.
    const std::string version = Quote((alone / "oe3d").string()) + " --version > /dev/null 2>&1";
    EXPECT_EQ(std::system(version.c_str()), 0);
}

// The command names a program's --help lists under "Subcommands:".
std::vector<std::string> ListedCommands(const std::string& help) {
    std::vector<std::string> names;
    const auto start = help.find("Subcommands:\n");
    if (start == std::string::npos) return names;
    std::istringstream lines(help.substr(start + 13));
    std::string line;
    while (std::getline(lines, line) && line.starts_with("  ")) {
        names.push_back(line.substr(2, line.find(' ', 2) - 2));
    }
    return names;
}

TEST_F(Programs, AnUnknownCommandIsAUsageErrorListingTheCommands) {
    const fs::path full = fs::path(OE3D_CLI_PATH).parent_path() / "oe3d-full";
    for (const fs::path& program : {fs::path(OE3D_CLI_PATH), full}) {
        SCOPED_TRACE(program.string());
        const auto run = [&](const std::string& args) {
            const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
            const std::string command = Quote(program.string()) + " " + args + " > " +
                                        Quote(out.string()) + " 2> " + Quote(err.string()) +
                                        " < /dev/null";
            const int status = std::system(command.c_str());
            return CliResult{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
        };
        const CliResult help = run("--help");
        ASSERT_EQ(help.code, 0) << help.err;
        const std::vector<std::string> commands = ListedCommands(help.out);
        ASSERT_GE(commands.size(), 10u) << help.out;
        for (const char* args : {"nosuch", "nosuch --help", "nosuch view.pcd --json"}) {
            SCOPED_TRACE(args);
            const CliResult result = run(args);
            EXPECT_EQ(result.code, 2);
            EXPECT_EQ(result.out, "");
            EXPECT_TRUE(result.err.starts_with("oe3d: unknown command 'nosuch'")) << result.err;
            for (const std::string& command : commands) {
                EXPECT_NE(result.err.find("\n  " + command + " "), std::string::npos)
                    << command << " not listed in\n"
                    << result.err;
            }
        }
        // A known command is still itself, and an option before any command is CLI11's.
        EXPECT_EQ(run("info --help").code, 0);
        EXPECT_EQ(run("--no-such-option").code, 2);
    }
}

}  // namespace
}  // namespace oe3d::testing
