#include "oe3d/server/request.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <set>

#include "oe3d/core/error.h"
#include "oe3d/io/pcd.h"
#include "oe3d/io/ply.h"
#include "oe3d/learning/agent.h"

namespace oe3d::server {
namespace {

using nlohmann::json;

constexpr int kMaxObjectIndex = 100000;

// The body as a JSON object with exactly the keys in `keys` (all of them required).
json ParseObject(std::string_view body, const Limits& limits,
                 std::initializer_list<std::string_view> keys) {
    if (body.size() > limits.max_body_bytes) {
        throw InvalidArgument("request body: " + std::to_string(body.size()) +
                              " bytes, more than the limit of " +
                              std::to_string(limits.max_body_bytes));
    }
    json j = json::parse(body.begin(), body.end(), nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) throw InvalidArgument("request body: not valid JSON");
    if (!j.is_object()) throw InvalidArgument("request body: expected a JSON object");
    for (const auto& [key, value] : j.items()) {
        if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
            std::string list;
            for (std::string_view k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
            // The key may be anything a client sent: quote at most a short, printable prefix.
            std::string shown;
            for (char c : key.substr(0, 40)) {
                shown += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
            }
            throw InvalidArgument("request body: unknown key '" + shown + "' (expected " + list +
                                  ")");
        }
    }
    for (std::string_view k : keys) {
        if (!j.contains(std::string(k))) {
            throw InvalidArgument("request body: missing key '" + std::string(k) + "'");
        }
    }
    return j;
}

std::string String(const json& j, const char* key) {
    const json& value = j.at(key);
    if (!value.is_string()) {
        throw InvalidArgument(std::string("request body: '") + key + "' must be a string");
    }
    return value.get<std::string>();
}

bool EndsWithNoCase(std::string_view text, std::string_view suffix) {
    if (text.size() < suffix.size()) return false;
    for (std::size_t i = 0; i < suffix.size(); ++i) {
        const char a = static_cast<char>(
            std::tolower(static_cast<unsigned char>(text[text.size() - suffix.size() + i])));
        if (a != suffix[i]) return false;
    }
    return true;
}

// True when `bytes` is well-formed UTF-8 (no overlong forms, surrogates or code points past
// U+10FFFF).
bool ValidUtf8(std::string_view bytes) {
    std::size_t i = 0;
    while (i < bytes.size()) {
        const auto c = static_cast<unsigned char>(bytes[i]);
        int extra = 0;
        std::uint32_t code = 0;
        if (c < 0x80) {
            ++i;
            continue;
        } else if ((c & 0xE0) == 0xC0) {
            extra = 1;
            code = c & 0x1F;
        } else if ((c & 0xF0) == 0xE0) {
            extra = 2;
            code = c & 0x0F;
        } else if ((c & 0xF8) == 0xF0) {
            extra = 3;
            code = c & 0x07;
        } else {
            return false;
        }
        if (i + static_cast<std::size_t>(extra) >= bytes.size()) return false;
        for (int k = 1; k <= extra; ++k) {
            const auto d = static_cast<unsigned char>(bytes[i + static_cast<std::size_t>(k)]);
            if ((d & 0xC0) != 0x80) return false;
            code = (code << 6) | (d & 0x3F);
        }
        static constexpr std::uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
        if (code < kMin[extra] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) {
            return false;
        }
        i += static_cast<std::size_t>(extra) + 1;
    }
    return true;
}

// The first number after `keyword` at the start of a header line, or -1 when the header (up to
// `end_marker`, or the first 64 KB) has no such line.
long long DeclaredCount(std::span<const std::uint8_t> bytes, std::string_view keyword,
                        std::string_view end_marker) {
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()),
                                std::min<std::size_t>(bytes.size(), 65536));
    std::size_t start = 0;
    while (start < text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(start, end - start);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (line.substr(0, end_marker.size()) == end_marker) break;
        if (line.substr(0, keyword.size()) == keyword) {
            std::string_view rest = line.substr(keyword.size());
            while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) {
                rest.remove_prefix(1);
            }
            long long value = 0;
            const auto [ptr, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), value);
            if (ec != std::errc() || ptr == rest.data()) return -1;
            return value;
        }
        start = end + 1;
    }
    return -1;
}

}  // namespace

void Limits::Validate() const {
    if (max_body_bytes == 0) throw InvalidArgument("server limit max_body_bytes: must be > 0");
    if (max_upload_bytes == 0) throw InvalidArgument("server limit max_upload_bytes: must be > 0");
    if (max_points == 0) throw InvalidArgument("server limit max_points: must be > 0");
    if (max_name_bytes == 0) throw InvalidArgument("server limit max_name_bytes: must be > 0");
}

std::string CheckCategoryName(std::string_view name, const Limits& limits) {
    if (name.empty()) throw InvalidArgument("category name: must not be empty");
    if (name.size() > limits.max_name_bytes) {
        throw InvalidArgument("category name: longer than " +
                              std::to_string(limits.max_name_bytes) + " bytes");
    }
    if (!ValidUtf8(name)) throw InvalidArgument("category name: not valid UTF-8");
    for (char c : name) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7F) {
            throw InvalidArgument("category name: must not contain control characters");
        }
    }
    if (name.front() == ' ' || name.back() == ' ') {
        throw InvalidArgument("category name: must not start or end with a space");
    }
    if (name == learning::kUnknown) {
        throw InvalidArgument(std::string("category name: '") + learning::kUnknown +
                              "' is reserved for rejected answers");
    }
    return std::string(name);
}

std::string CheckSceneName(std::string_view name, const Limits& limits) {
    if (name.empty()) throw InvalidArgument("scene name: must not be empty");
    if (name.size() > limits.max_name_bytes) {
        throw InvalidArgument("scene name: longer than " + std::to_string(limits.max_name_bytes) +
                              " bytes");
    }
    for (char c : name) {
        const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ||
                        c == '_' || c == '+';
        if (!ok) {
            throw InvalidArgument(
                "scene name: only letters, digits, '.', '-', '_' and '+' are allowed");
        }
    }
    if (name.front() == '.') throw InvalidArgument("scene name: must not start with '.'");
    if (!EndsWithNoCase(name, ".pcd") && !EndsWithNoCase(name, ".ply")) {
        throw InvalidArgument("scene name: must end in .pcd or .ply");
    }
    return std::string(name);
}

ObjectRequest ParseObjectRequest(std::string_view body, const Limits& limits) {
    const json j = ParseObject(body, limits, {"scene", "object", "category"});
    ObjectRequest request;
    request.scene = CheckSceneName(String(j, "scene"), limits);
    const json& object = j.at("object");
    if (!object.is_number_integer()) {
        throw InvalidArgument("request body: 'object' must be an integer");
    }
    const auto index = object.is_number_unsigned()
                           ? static_cast<long long>(std::min<std::uint64_t>(
                                 object.get<std::uint64_t>(), kMaxObjectIndex + 1ull))
                           : object.get<long long>();
    if (index < 0 || index > kMaxObjectIndex) {
        throw InvalidArgument("request body: 'object' must be in 0.." +
                              std::to_string(kMaxObjectIndex));
    }
    request.object = static_cast<int>(index);
    request.category = CheckCategoryName(String(j, "category"), limits);
    return request;
}

std::string ParseForgetRequest(std::string_view body, const Limits& limits) {
    const json j = ParseObject(body, limits, {"category"});
    return CheckCategoryName(String(j, "category"), limits);
}

RenameRequest ParseRenameRequest(std::string_view body, const Limits& limits) {
    const json j = ParseObject(body, limits, {"from", "to"});
    RenameRequest request{CheckCategoryName(String(j, "from"), limits),
                          CheckCategoryName(String(j, "to"), limits)};
    if (request.from == request.to) {
        throw InvalidArgument("rename: 'from' and 'to' are the same name");
    }
    return request;
}

io::PointCloud ParseUpload(std::span<const std::uint8_t> bytes, std::string_view name,
                           const Limits& limits) {
    const std::string checked = CheckSceneName(name, limits);
    const std::string label = "upload " + checked;
    if (bytes.empty()) throw InvalidArgument(label + ": empty file");
    if (bytes.size() > limits.max_upload_bytes) {
        throw InvalidArgument(label + ": " + std::to_string(bytes.size()) +
                              " bytes, more than the limit of " +
                              std::to_string(limits.max_upload_bytes));
    }
    const bool pcd = EndsWithNoCase(checked, ".pcd");
    const long long declared = pcd ? DeclaredCount(bytes, "POINTS", "DATA")
                                   : DeclaredCount(bytes, "element vertex", "end_header");
    if (declared > static_cast<long long>(limits.max_points)) {
        throw InvalidArgument(label + ": declares " + std::to_string(declared) +
                              " points, more than the limit of " +
                              std::to_string(limits.max_points));
    }
    io::PointCloud cloud;
    try {
        cloud = pcd ? io::ParsePcd(bytes, checked) : io::ParsePly(bytes, checked);
    } catch (const Error& error) {
        throw InvalidArgument(label + ": " + error.what());
    }
    if (cloud.empty()) throw InvalidArgument(label + ": no finite points");
    if (cloud.size() > limits.max_points) {
        throw InvalidArgument(label + ": " + std::to_string(cloud.size()) +
                              " points, more than the limit of " +
                              std::to_string(limits.max_points));
    }
    return cloud;
}

}  // namespace oe3d::server
