// What a client of `oe3d serve` sends, parsed and checked before anything is done with it: the
// JSON bodies of the API's POST requests, scene names, category names and uploaded clouds.
// Every function here is a pure function of its arguments that either returns a checked value
// or throws InvalidArgument (a bad request: the server answers 400 with what()) whose what() is
// one line; none of them touches a file or the memory. They are what fuzz/server_request_fuzz
// runs (docs/serve.md).
//
// Threading: pure functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "oe3d/io/point_cloud.h"

namespace oe3d::server {

// Limits on what a client may send; the defaults suit a Kinect-class sensor's scenes.
struct Limits {
    std::size_t max_body_bytes = 64 * 1024;           // a JSON request body
    std::size_t max_upload_bytes = 64 * 1024 * 1024;  // an uploaded PCD / PLY file
    std::size_t max_points = 1'000'000;               // finite points of an uploaded scene
    std::size_t max_name_bytes = 200;                 // a category or scene name

    // Throws InvalidArgument naming the limit when one is zero.
    void Validate() const;
};

// POST /api/teach and /api/correct: {"scene": "learn0.pcd", "object": 2, "category": "mug"}.
struct ObjectRequest {
    std::string scene;
    int object = 0;
    std::string category;
};

// POST /api/rename: {"from": "mug", "to": "cup"}.
struct RenameRequest {
    std::string from;
    std::string to;
};

// Parses a teach or correct body. Unknown keys are refused (a misspelt "categroy" would
// otherwise be silently ignored). InvalidArgument: not JSON, not an object, a missing or
// mistyped key, an object index outside 0..100000, a bad scene or category name.
ObjectRequest ParseObjectRequest(std::string_view body, const Limits& limits);
// POST /api/forget: {"category": "mug"}.
std::string ParseForgetRequest(std::string_view body, const Limits& limits);
RenameRequest ParseRenameRequest(std::string_view body, const Limits& limits);

// A category name as the memory takes it: 1..max_name_bytes bytes of UTF-8 without control
// characters, not "unknown" (learning::kUnknown, the answer for rejected objects), no leading
// or trailing space. Returns it unchanged.
std::string CheckCategoryName(std::string_view name, const Limits& limits);

// A scene name: a file name (no folder) of 1..max_name_bytes bytes of letters, digits, '.', '-',
// '_' and '+', not starting with '.', ending in .pcd or .ply (any case). Returns it unchanged.
std::string CheckSceneName(std::string_view name, const Limits& limits);

// An uploaded scene: `bytes` parsed as PCD or PLY by the extension of `name` (CheckSceneName),
// at most max_upload_bytes long and at most max_points points after parsing (the header's
// declared size is checked before the data is decoded). A cloud the readers refuse, an empty
// cloud, or one over the limits is InvalidArgument "upload NAME: <reason>".
io::PointCloud ParseUpload(std::span<const std::uint8_t> bytes, std::string_view name,
                           const Limits& limits);

}  // namespace oe3d::server
