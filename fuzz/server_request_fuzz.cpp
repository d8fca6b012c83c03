// libFuzzer target: what a client of `oe3d serve` sends, through the API's parsers
// (server/request.h). The first byte picks the parser: a teach / correct body, a forget body, a
// rename body, a category name, a scene name, or an upload (PCD or PLY by the second byte), the
// rest is the input. Each must return a checked value or throw InvalidArgument with a one-line
// message; anything else (a crash, a sanitizer report, another exception) is a bug. Small limits
// make the limit checks reachable.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "oe3d/core/error.h"
#include "oe3d/server/request.h"

namespace {

void OneLine(const char* text) {
    if (std::strchr(text, '\n') != nullptr) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    using namespace oe3d::server;
    Limits limits;
    limits.max_body_bytes = 4096;
    limits.max_upload_bytes = 1 << 16;
    limits.max_points = 20000;
    limits.max_name_bytes = 64;
    const std::uint8_t kind = data[0] % 6;
    const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
    try {
        switch (kind) {
            case 0: {
                const ObjectRequest r = ParseObjectRequest(text, limits);
                if (r.object < 0 || r.category.empty() || r.scene.empty()) __builtin_trap();
                if (r.category.size() > limits.max_name_bytes) __builtin_trap();
                if (r.scene.find('/') != std::string::npos) __builtin_trap();
                break;
            }
            case 1:
                if (ParseForgetRequest(text, limits).empty()) __builtin_trap();
                break;
            case 2: {
                const RenameRequest r = ParseRenameRequest(text, limits);
                if (r.from == r.to) __builtin_trap();
                break;
            }
            case 3:
                CheckCategoryName(text, limits);
                break;
            case 4: {
                const std::string name = CheckSceneName(text, limits);
                if (name.find('/') != std::string::npos || name.front() == '.') __builtin_trap();
                break;
            }
            default: {
                if (size < 2) return 0;
                const char* name = data[1] % 2 == 0 ? "fuzz.pcd" : "fuzz.ply";
                const auto cloud = ParseUpload({data + 2, size - 2}, name, limits);
                if (cloud.empty() || cloud.size() > limits.max_points) __builtin_trap();
                break;
            }
        }
    } catch (const oe3d::InvalidArgument& error) {
        OneLine(error.what());
    }
    return 0;
}
