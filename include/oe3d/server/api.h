// The teaching page's server logic (issue 17; Kasaei IROS 2019 section V-C, the demonstration
// of a person teaching a robot from table-top scenes): the JSON API of `oe3d serve`, with no
// HTTP in it, so that tests, the benchmark and the fuzzer call it directly. http.h puts it
// behind cpp-httplib. Every endpoint, its request, response and errors: docs/serve.md.
//
// A scene (a file of the scenes folder, or a PCD / PLY uploaded by a client) is segmented as
// `oe3d scene` segments it (scene::SegmentTableTop with the same SegmentationParams), its
// objects' features extracted with the memory's parameters (AgentParams::Extraction), and kept
// in a small cache; recognition is recomputed on every request that shows the scene, with the
// latest committed memory (another process may have taught it), and with the unknown rule of
// `oe3d scene recognize` (ServerParams::unknown_threshold, else the memory's own).
//
// Safety: every client input goes through request.h's checks first; a request that fails them,
// or names a scene, object or category that does not exist, changes nothing. One change to the
// memory at a time per server (a lock, waited for up to memory_timeout, then 503 busy); across
// processes the memory's own write lock serialises changes (its BusyError is 503 too). Handle
// never throws: every error becomes a status and a one-line {"error": ...}.
//
// Threading: Handle may be called from any number of threads at once (the HTTP server's
// workers); the memory is used under one lock, the scene cache under another, and segmentation
// runs outside both.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "oe3d/learning/agent.h"
#include "oe3d/scene/segmentation.h"
#include "oe3d/server/request.h"

namespace oe3d::server {

struct ServerParams {
    std::filesystem::path memory;  // the memory file
    // Scenes the page lists: the .pcd and .ply files of this folder (not its sub-folders);
    // empty = uploaded scenes only.
    std::filesystem::path scenes;
    scene::SegmentationParams segmentation;  // as `oe3d scene` (same defaults)
    // As `oe3d scene recognize --unknown-threshold`: 0 = the memory's own setting.
    double unknown_threshold = 0.0;
    // When the memory file does not exist: the parameters it is created with at the first
    // teach or correct, its shared dictionary clustered from that scene's objects (as `oe3d
    // scene teach --create` without --pool). nullopt: a missing memory is an error at start.
    std::optional<learning::AgentParams> create;
    Limits limits;
    std::size_t max_uploads = 32;         // uploaded scenes kept (in memory, never written)
    std::size_t max_cached_scenes = 16;   // segmented scenes kept (least recently used dropped)
    std::size_t max_view_points = 80000;  // points sent to the 3D view (every k-th point)
    int threads = 2;                      // feature extraction over a scene's objects
    std::chrono::milliseconds memory_timeout{5000};  // the server's lock, and the memory's

    // Throws InvalidArgument naming the parameter.
    void Validate() const;
};

struct Request {
    std::string method;  // "GET", "POST", ...
    std::string path;    // "/api/scenes/learn0.pcd"
    std::map<std::string, std::string> query;
    std::string body;
};

struct Response {
    int status = 200;
    std::string content_type = "application/json";
    std::string body;
};

class Api {
  public:
    // Validates `params`, opens the memory when it exists (IoError, FormatError, BusyError as
    // memory::Memory::Open) and checks the scenes folder exists (IoError). A missing memory
    // without params.create is InvalidInput.
    explicit Api(ServerParams params);
    ~Api();
    Api(const Api&) = delete;
    Api& operator=(const Api&) = delete;

    // Answers one request (docs/serve.md). Never throws.
    Response Handle(const Request& request);

    const ServerParams& params() const;

  private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace oe3d::server
