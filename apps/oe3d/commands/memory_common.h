// What the memory commands (init, teach, recognize, correct, categories, info, forget, rename,
// update-topics) share: the MEMORY argument, --timeout and --json options, loading and
// describing views, progress lines, and the JSON forms of results.
#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.h"
#include "oe3d/features/features.h"
#include "oe3d/learning/agent.h"
#include "oe3d/memory/memory.h"

namespace oe3d::cli {

// Options every memory command has.
struct MemoryOptions {
    std::string memory;     // the memory file
    double timeout = 10.0;  // seconds to wait for the write lock
    bool json = false;

    std::chrono::milliseconds Timeout() const;
};

// Adds MEMORY (positional, required), --timeout and --json.
void AddMemoryOptions(CLI::App& app, MemoryOptions& options, bool with_timeout = true);

// Loads every view and runs the feature pipeline on it (in parallel over views), before anything
// is written; a view that cannot be read or has too few points is an error naming its file.
std::vector<features::ViewFeatures> LoadViews(const std::vector<std::string>& paths,
                                              const features::FeatureParams& params, int threads);

// LoadViews with `memory`'s parameters while a second thread reads the memory's latest state
// (Memory::Refresh), so that the command's first use of the memory finds it read. A view's
// error is the one reported when both fail (as when the two ran one after the other).
std::vector<features::ViewFeatures> LoadViewsWhileReading(memory::Memory& memory,
                                                          const std::vector<std::string>& paths);

// A progress line on stderr ("label 12/40"), shown only when stderr is a terminal and the work
// has lasted over a second; erased by Done().
class Progress {
  public:
    Progress(std::string label, std::size_t total);
    ~Progress();
    void Step(std::size_t done);
    void Done();

  private:
    std::string label_;
    std::size_t total_;
    std::chrono::steady_clock::time_point start_;
    bool shown_ = false;
    bool enabled_;
};

nlohmann::json ToJson(const learning::Recognition& recognition);
nlohmann::json ToJson(const memory::TeachResult& result);

// Prints `json` (one document, indented) to stdout.
void PrintJson(const nlohmann::json& json);

// Ends the program with `code` once stdout and stderr are flushed (exit code 1 and a line on
// stderr when stdout cannot be written), without destroying what the command built: the kernel
// takes back a loaded memory's tens of megabytes at once, where freeing them piece by piece took
// about 5 ms of a recognition at 10,000 instances (docs/memory.md). Only once the command's work
// is done: committed and printed.
[[noreturn]] void FinishNow(int code);

// "0.123456" style distance text for human-readable output.
std::string DistanceText(double distance);

}  // namespace oe3d::cli
