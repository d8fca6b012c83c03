#include "oe3d/evaluation/json_files.h"

#include "oe3d/core/error.h"
#include "oe3d/evaluation/feature_cache.h"

namespace oe3d::evaluation {

using nlohmann::json;

void WriteJson(const std::filesystem::path& file, const json& value) {
    const std::string text = value.dump(1) + "\n";
    if (file.has_parent_path()) {
        std::error_code error;
        std::filesystem::create_directories(file.parent_path(), error);
    }
    WriteFileAtomically(file, std::span<const std::uint8_t>(
                                  reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

json ReadJson(const std::filesystem::path& file) {
    const auto bytes = ReadFileBytes(file);
    try {
        return json::parse(bytes.begin(), bytes.end());
    } catch (const json::exception& error) {
        throw FormatError(file.string() + ": not valid JSON (" + error.what() + ")");
    }
}

}  // namespace oe3d::evaluation
