// Sub-commands register themselves: each apps/oe3d/commands/<name>.cpp defines one
// OE3D_COMMAND(...) and main.cpp never changes when a command is added.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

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

// True when standard error is a terminal (progress lines are shown only then).
bool StderrIsTerminal();

}  // namespace oe3d::cli

#define OE3D_CONCAT_INNER(a, b) a##b
#define OE3D_CONCAT(a, b) OE3D_CONCAT_INNER(a, b)
#define OE3D_COMMAND(name, description, setup)                                                  \
    static const ::oe3d::cli::Registrar OE3D_CONCAT(oe3d_command_, __LINE__)(name, description, \
                                                                             setup)
