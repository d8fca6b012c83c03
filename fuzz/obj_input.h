// The input layout of the OBJ fuzz target (obj_fuzz.cpp), shared with the regression replay
// (tests/io/regressions_test.cpp) and the seeds in fuzz/corpus/obj:
//   <OBJ bytes>\n@@ <name>\n<bytes of resource name>\n@@ <name>\n<bytes> ...
// The OBJ runs to the first "\n@@ "; each resource (an MTL or a texture) runs from the line
// naming it to the next "\n@@ " or the end. The ResourceReader serves these by name and throws
// IoError for any other, as a folder or an archive without the file would.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/io/obj.h"

namespace oe3d::fuzz {

struct ObjInput {
    std::span<const std::uint8_t> obj;
    std::map<std::string, std::span<const std::uint8_t>> resources;  // the first of a name wins

    io::ResourceReader Reader() const {
        return [this](const std::string& relative) {
            const auto found = resources.find(relative);
            if (found == resources.end()) throw IoError(relative + ": no such resource");
            return std::vector<std::uint8_t>(found->second.begin(), found->second.end());
        };
    }
};

inline ObjInput SplitObjInput(std::span<const std::uint8_t> data) {
    const std::string_view text(reinterpret_cast<const char*>(data.data()), data.size());
    constexpr std::string_view kMarker = "\n@@ ";
    ObjInput input;
    std::size_t at = text.find(kMarker);
    input.obj = data.first(at == std::string_view::npos ? data.size() : at);
    while (at != std::string_view::npos) {
        const std::size_t name_start = at + kMarker.size();
        const std::size_t name_end = std::min(text.find('\n', name_start), text.size());
        const std::size_t body = std::min(name_end + 1, text.size());
        const std::size_t next = text.find(kMarker, body);
        const std::size_t end = next == std::string_view::npos ? text.size() : next;
        input.resources.emplace(std::string(text.substr(name_start, name_end - name_start)),
                                data.subspan(body, end - body));
        at = next;
    }
    return input;
}

inline std::vector<std::uint8_t> JoinObjInput(
    std::string_view obj,
    const std::vector<std::pair<std::string, std::vector<std::uint8_t>>>& resources) {
    std::vector<std::uint8_t> out(obj.begin(), obj.end());
    for (const auto& [name, bytes] : resources) {
        const std::string line = "\n@@ " + name + "\n";
        out.insert(out.end(), line.begin(), line.end());
        out.insert(out.end(), bytes.begin(), bytes.end());
    }
    return out;
}

}  // namespace oe3d::fuzz
