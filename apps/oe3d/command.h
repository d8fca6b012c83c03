// Sub-commands register themselves: each apps/oe3d/commands/<name>.cpp defines one
// OE3D_COMMAND(...) and main.cpp never changes when a command is added.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "oe3d/evaluation/progress.h"

namespace oe3d::cli {

// Adds the sub-command's options to `app` (a sub-command of the main program) and returns the
// function that runs it after parsing; its return value is the exit code.
using CommandSetup = std::function<std::function<int()>(CLI::App& app)>;

struct Command {
    std::string name;
    std::string description;
    CommandSetup setup;
};

std::vector<Command>& Registry();

struct Registrar {
    Registrar(std::string name, std::string description, CommandSetup setup);
};

// True when standard error is a terminal (the memory commands' in-place counters are shown
// only then; the long jobs' progress lines always are).
bool StderrIsTerminal();

// Adds the "Example:" footer to a command's --help.
void SetExample(CLI::App& app, const std::string& example);

// One line "oe3d: <line>" on standard error, terminal or not (a log shows a long job moving).
void Note(const std::string& line);

// A progress callback that Notes one line per finished fold / run / configuration:
// "<label>: fold 3/10 done (accuracy 0.7833), 12.4 s elapsed, about 29 s left".
evaluation::ProgressCallback ProgressLines(std::string label);

// "12.4 s", "3 min 12 s", "1 h 05 min".
std::string DurationText(double seconds);

// oe3d only (forward.cpp): whether `name` is one of oe3d-full's drawing commands, and running
// it there: execs oe3d-full (beside this program) with `argv`; returns only on failure, with
// exit code 1 after a one-line error.
bool IsDrawingCommand(const std::string& name);
int RunInFullProgram(char** argv);

}  // namespace oe3d::cli

#define OE3D_CONCAT_INNER(a, b) a##b
#define OE3D_CONCAT(a, b) OE3D_CONCAT_INNER(a, b)
#define OE3D_COMMAND(name, description, setup)                                                  \
    static const ::oe3d::cli::Registrar OE3D_CONCAT(oe3d_command_, __LINE__)(name, description, \
                                                                             setup)
