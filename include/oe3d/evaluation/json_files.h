// Reading and writing the evaluation's JSON files (results, sweep entries).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace oe3d::evaluation {

// Writes `value` (pretty-printed) atomically (a temporary file, then rename).
void WriteJson(const std::filesystem::path& file, const nlohmann::json& value);
// Reads a JSON file; IoError when unreadable, FormatError naming it when not JSON.
nlohmann::json ReadJson(const std::filesystem::path& file);

}  // namespace oe3d::evaluation
