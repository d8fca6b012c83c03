// The oe3d program: dispatches to the registered sub-commands and maps errors to exit codes:
// 0 success, 1 bad input (a file that cannot be read or used), 2 usage (unknown option,
// absurd parameter), 3 busy (another process holds the memory past the timeout), 70 internal
// error (a bug: please report it with the command line).
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <string>

#include "command.h"
#include "oe3d/core/error.h"

namespace oe3d::cli {

std::vector<Command>& Registry() {
    static std::vector<Command> commands;
    return commands;
}

Registrar::Registrar(std::string name, std::string description, CommandSetup setup) {
    Registry().push_back({std::move(name), std::move(description), std::move(setup)});
}

bool StderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

void SetExample(CLI::App& app, const std::string& example) {
    app.footer("\nExample:\n  " + example + "\n");
}

void Note(const std::string& line) {
    std::fprintf(stderr, "oe3d: %s\n", line.c_str());
    std::fflush(stderr);
}

std::string DurationText(double seconds) {
    char text[48];
    if (!(seconds >= 0.0)) seconds = 0.0;
    if (seconds < 100.0) {
        std::snprintf(text, sizeof text, "%.1f s", seconds);
    } else if (seconds < 3600.0) {
        const long s = std::lround(seconds);
        std::snprintf(text, sizeof text, "%ld min %02ld s", s / 60, s % 60);
    } else {
        const long m = std::lround(seconds / 60.0);
        std::snprintf(text, sizeof text, "%ld h %02ld min", m / 60, m % 60);
    }
    return text;
}

evaluation::ProgressCallback ProgressLines(std::string label) {
    return [label = std::move(label)](const evaluation::ProgressStep& step) {
        std::string line = label + ": " + std::string(step.unit) + " " + std::to_string(step.done) +
                           "/" + std::to_string(step.total) +
                           (step.error.empty() ? " done" : " FAILED: " + std::string(step.error));
        if (step.score >= 0.0) {
            char score[48];
            std::snprintf(score, sizeof score, " (%s %.4f)",
                          step.unit == "run" ? "GCA" : "accuracy", step.score);
            line += score;
        }
        line += ", " + DurationText(step.elapsed_seconds) + " elapsed";
        if (step.done < step.total) {
            line += ", about " + DurationText(step.remaining_seconds) + " left";
        }
        Note(line);
    };
}

}  // namespace oe3d::cli

namespace {

// `oe3d NAME ...` with NAME no command's: a usage error naming it, with the commands (without
// this, CLI11 reads NAME as a stray argument, and `oe3d NAME --help` prints the main help).
int UnknownCommand(const std::string& name, const std::vector<oe3d::cli::Command>& commands) {
    std::size_t width = 0;
    for (const auto& command : commands) width = std::max(width, command.name.size());
    std::string text = "oe3d: unknown command '" + name + "'; the commands are:\n";
    for (const auto& command : commands) {
        text += "  " + command.name + std::string(width + 2 - command.name.size(), ' ') +
                command.description + "\n";
    }
    text += "(oe3d COMMAND --help lists a command's options)\n";
    std::fputs(text.c_str(), stderr);
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace oe3d;
    CLI::App app{"oe3d: open-ended 3D object category learning and recognition"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "oe3d 0.1.0");

#ifdef OE3D_FORWARD_DRAWING
    if (argc > 1 && cli::IsDrawingCommand(argv[1])) return cli::RunInFullProgram(argv);
#endif
    auto& commands = cli::Registry();
    std::sort(commands.begin(), commands.end(),
              [](const auto& a, const auto& b) { return a.name < b.name; });
    // Only the command named on the line gets its options (building every command's costs a
    // few milliseconds of start-up); without a command name all get them, so that the
    // program's --help and its errors see them.
    const std::string named = argc > 1 ? argv[1] : "";
    const bool known = std::any_of(commands.begin(), commands.end(),
                                   [&](const auto& command) { return command.name == named; });
    if (argc > 1 && argv[1][0] != '-' && !known) return UnknownCommand(named, commands);
    std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
    for (const auto& command : commands) {
        CLI::App* sub = app.add_subcommand(command.name, command.description);
        if (!known || command.name == named) runners.emplace_back(sub, command.setup(*sub));
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& error) {
        // --help and --version print and succeed; every other parse error is a usage error.
        const int code = app.exit(error);
        return code == 0 ? 0 : 2;
    }
    try {
        for (auto& [sub, runner] : runners) {
            if (sub->parsed()) return runner();
        }
        return 2;
    } catch (const InvalidArgument& error) {
        std::fprintf(stderr, "oe3d: %s\n", error.what());
        return 2;
    } catch (const BusyError& error) {
        std::fprintf(stderr, "oe3d: %s\n", error.what());
        return 3;
    } catch (const Error& error) {
        std::fprintf(stderr, "oe3d: %s\n", error.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "oe3d: out of memory\n");
        return 1;
    } catch (const std::exception& error) {
        std::fprintf(stderr, "oe3d: internal error: %s\n", error.what());
        return 70;
    }
}
