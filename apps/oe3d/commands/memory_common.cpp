#include "memory_common.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <future>
#include <mutex>

#include "command.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/io/cloud_file.h"

namespace oe3d::cli {

std::chrono::milliseconds MemoryOptions::Timeout() const {
    if (!(timeout >= 0.0) || timeout > 86400.0) {
        throw InvalidArgument("--timeout: must be between 0 and 86400 seconds");
    }
    return std::chrono::milliseconds(static_cast<std::int64_t>(timeout * 1000.0));
}

void AddMemoryOptions(CLI::App& app, MemoryOptions& options, bool with_timeout) {
    app.add_option("MEMORY", options.memory, "The memory file (e.g. kitchen.oe3d)")->required();
    if (with_timeout) {
        app.add_option("--timeout", options.timeout,
                       "Seconds to wait while another process writes the memory (then exit 3)")
            ->capture_default_str();
    }
    app.add_flag("--json", options.json, "Print the result as JSON");
}

std::vector<features::ViewFeatures> LoadViews(const std::vector<std::string>& paths,
                                              const features::FeatureParams& params, int threads) {
    params.Validate();
    std::vector<features::ViewFeatures> views(paths.size());
    features::FeatureParams one = params;
    one.threads = paths.size() > 1 ? 1 : params.threads;
    Progress progress("extracting features", paths.size());
    std::atomic<std::size_t> done{0};
    std::mutex progress_lock;
    ParallelForDynamic(paths.size(), paths.size() > 1 ? threads : 1, [&](std::size_t i) {
        const std::string& path = paths[i];
        io::PointCloud cloud = io::LoadCloud(path);
        try {
            views[i] = features::ExtractFeatures(cloud, one);
        } catch (const InvalidInput& error) {
            throw InvalidInput(path + ": " + error.what());
        }
        const std::size_t finished = ++done;
        std::lock_guard guard(progress_lock);
        progress.Step(finished);
    });
    progress.Done();
    return views;
}

std::vector<features::ViewFeatures> LoadViewsWhileReading(memory::Memory& memory,
                                                          const std::vector<std::string>& paths) {
    const auto extraction = memory.params().Extraction();
    const int threads = memory.params().method.threads;
    // The memory is used by the second thread alone until it is joined.
    auto reading = std::async(std::launch::async, [&memory] { memory.Refresh(); });
    std::vector<features::ViewFeatures> views;
    try {
        views = LoadViews(paths, extraction, threads);
    } catch (...) {
        reading.wait();
        throw;
    }
    reading.get();
    return views;
}

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)),
      total_(total),
      start_(std::chrono::steady_clock::now()),
      enabled_(StderrIsTerminal()) {}

Progress::~Progress() { Done(); }

void Progress::Step(std::size_t done) {
    if (!enabled_) return;
    if (!shown_ && std::chrono::steady_clock::now() - start_ < std::chrono::seconds(1)) return;
    shown_ = true;
    std::fprintf(stderr, "\r%s %zu/%zu", label_.c_str(), done, total_);
    std::fflush(stderr);
}

void Progress::Done() {
    if (shown_) {
        std::fprintf(stderr, "\r\033[K");
        std::fflush(stderr);
    }
    shown_ = false;
    enabled_ = false;
}

nlohmann::json ToJson(const learning::Recognition& recognition) {
    nlohmann::json ranking = nlohmann::json::array();
    for (const auto& score : recognition.ranking) {
        ranking.push_back({{"category", score.category}, {"distance", score.distance}});
    }
    return {{"category", recognition.category},
            {"distance", recognition.distance},
            {"ranking", ranking}};
}

nlohmann::json ToJson(const memory::TeachResult& result) {
    return {{"category", result.category},
            {"created", result.created},
            {"category_instances", result.category_instances},
            {"instance_ids", result.instance_ids}};
}

void PrintJson(const nlohmann::json& json) { std::printf("%s\n", json.dump(2).c_str()); }

void FinishNow(int code) {
    if (std::fflush(stdout) != 0) {
        std::fprintf(stderr, "oe3d: cannot write the output: %s\n", std::strerror(errno));
        code = 1;
    }
    std::fflush(stderr);
    std::_Exit(code);
}

std::string DistanceText(double distance) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6f", distance);
    return text;
}

}  // namespace oe3d::cli
