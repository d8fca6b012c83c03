// `oe3d serve MEMORY [--scenes DIR] [--port 8080] [--host 127.0.0.1]`: the teaching page
// (issue 17, docs/serve.md). A person opens http://127.0.0.1:8080/, picks a scene, clicks an
// object and names it; every object's answer updates.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "agent_options.h"
#include "command.h"
#include "drawing_commands.h"
#include "oe3d/core/error.h"
#include "oe3d/server/api.h"
#include "oe3d/server/http.h"
#include "scene_options.h"

namespace oe3d::cli {
namespace {

namespace fs = std::filesystem;

struct ServeOptions {
    std::string memory;
    std::string scenes;
    std::string host = "127.0.0.1";
    int port = 8080;
    double unknown_threshold = 0.0;
    bool create = false;
    std::string method;
    AgentOptions agent;
    SegmentationOptions segmentation;
    int threads = 2;
    double timeout = 5.0;
    double max_upload_mb = 64.0;
    std::size_t max_points = server::Limits{}.max_points;
    std::size_t max_uploads = server::ServerParams{}.max_uploads;
    std::string web;
    std::string three = "/usr/share/javascript/three";
};

// The page: --web, else the source tree's web/ (a build tree), else share/oe3d/web beside the
// installed program.
fs::path WebFolder(const ServeOptions& options) {
    if (!options.web.empty()) return options.web;
    if (fs::is_regular_file(fs::path(OE3D_WEB_DIR) / "index.html")) return OE3D_WEB_DIR;
    std::error_code error;
    const fs::path exe = fs::read_symlink("/proc/self/exe", error);
    if (!error) {
        const fs::path installed = exe.parent_path().parent_path() / "share" / "oe3d" / "web";
        if (fs::is_regular_file(installed / "index.html")) return installed;
    }
    return OE3D_WEB_DIR;
}

int RunServe(const ServeOptions& options) {
    server::ServerParams params;
    params.memory = options.memory;
    params.scenes = options.scenes;
    params.segmentation = options.segmentation.Resolve();
    params.unknown_threshold = options.unknown_threshold;
    params.threads = options.threads;
    if (!(options.timeout >= 0.0 && options.timeout <= 3600.0)) {
        throw InvalidArgument("--timeout: must be in 0..3600 seconds");
    }
    params.memory_timeout = std::chrono::milliseconds(static_cast<long>(options.timeout * 1000));
    if (!(options.max_upload_mb > 0.0 && options.max_upload_mb <= 4096.0)) {
        throw InvalidArgument("--max-upload-mb: must be in (0, 4096]");
    }
    params.limits.max_upload_bytes = static_cast<std::size_t>(options.max_upload_mb * 1048576.0);
    params.limits.max_points = options.max_points;
    params.max_uploads = options.max_uploads;
    if (!options.create && (!options.method.empty() || !options.agent.Empty())) {
        throw InvalidArgument("--method and the agent parameters need --create");
    }
    if (options.create && !fs::exists(options.memory)) {
        learning::AgentParams create = options.agent.Params();
        if (!options.method.empty()) create.method.method = options.method;
        create.method.seed = params.segmentation.seed;
        create.Validate();
        create.RejectIgnored(options.agent.Given());
        params.create = create;
    }
    server::Api api(std::move(params));
    server::HttpParams http;
    http.host = options.host;
    http.port = options.port;
    http.web = WebFolder(options);
    http.three = options.three;
    if (!fs::is_regular_file(http.three / "build" / "three.min.js")) {
        Note(http.three.string() +
             "/build/three.min.js not found (Debian package libjs-three): the page has no 3D view");
    }
    server::HttpServer server(api, http);

    // SIGINT / SIGTERM stop the server: blocked in every thread, taken by one that waits.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    const int port = server.Bind();
    std::thread([&server, signals] {
        int received = 0;
        sigwait(&signals, &received);
        server.Stop();
    }).detach();
    std::string shown_host = options.host;
    if (shown_host.find(':') != std::string::npos) shown_host = "[" + shown_host + "]";
    std::printf("oe3d serve: listening on http://%s:%d/ (memory %s%s%s)\n", shown_host.c_str(),
                port, options.memory.c_str(), options.scenes.empty() ? "" : ", scenes ",
                options.scenes.c_str());
    std::fflush(stdout);
    server.Run();
    std::printf("oe3d serve: stopped\n");
    return 0;
}

std::function<int()> Setup(CLI::App& app) {
    auto options = std::make_shared<ServeOptions>();
    SetExample(app,
               "oe3d serve kitchen.oe3d --scenes ../shared/data/mosd_learn --create --method "
               "hybrid\n  then open http://127.0.0.1:8080/");
    app.add_option("MEMORY", options->memory, "Memory file")->required();
    app.add_option("--scenes", options->scenes, "Folder of scenes (.pcd, .ply) the page lists")
        ->check(CLI::ExistingDirectory);
    app.add_option("--port", options->port, "TCP port (0 = any free port, printed)")
        ->capture_default_str();
    app.add_option("--host", options->host,
                   "Address to listen on (only this machine unless you change it)")
        ->capture_default_str();
    app.add_option("--unknown-threshold", options->unknown_threshold,
                   "Answer unknown when the distance over the category's spread "
                   "exceeds this (0 = the memory's own setting)")
        ->capture_default_str();
    app.add_flag("--create", options->create,
                 "Create the memory when it does not exist (an empty agent), at the first teach");
    app.add_option("--method", options->method, "With --create: the method (default hybrid)");
    app.add_option("--threads", options->threads, "Threads (0 = all cores)")->capture_default_str();
    app.add_option("--timeout", options->timeout,
                   "Seconds to wait for the memory's write lock (then the page is told busy)")
        ->capture_default_str();
    app.add_option("--max-upload-mb", options->max_upload_mb, "Largest scene upload, MiB")
        ->capture_default_str();
    app.add_option("--max-points", options->max_points, "Most finite points of a scene")
        ->capture_default_str();
    app.add_option("--max-uploads", options->max_uploads, "Most uploaded scenes kept")
        ->capture_default_str();
    app.add_option("--web", options->web, "Folder of the page (default: the one built in)");
    app.add_option("--three", options->three, "Folder of three.js (Debian libjs-three)")
        ->capture_default_str();
    AddSegmentationOptions(app, options->segmentation);
    options->agent.Add(app, AgentOptions::Fields::kAll,
                       {"method", "seed", "threads", "unknown_threshold"});
    return [options]() { return RunServe(*options); };
}

}  // namespace

OE3D_COMMAND(kServeCommand.name, kServeCommand.description, Setup);

}  // namespace oe3d::cli
