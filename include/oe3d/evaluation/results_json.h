// Result files: every evaluation writes one JSON object with its kind ("crossval" or
// "open-ended"), the method, every parameter and seed, per-fold / per-run numbers and their
// summaries. A file may also hold {"results": [object, ...]} (several methods, one file).
// The fields are listed in docs/evaluation.md ("Result files").
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/evaluation/json_files.h"
#include "oe3d/evaluation/open_ended.h"

namespace oe3d::evaluation {

inline constexpr int kResultFormatVersion = 1;

nlohmann::json ToJson(const CrossValResult& result);
nlohmann::json ToJson(const OpenEndedResult& result);
nlohmann::json ParamsJson(const learning::AgentParams& params);

// The result objects of a file: the object itself, or the members of its "results" array.
// FormatError when a result has no "kind" or another format version.
std::vector<nlohmann::json> ResultObjects(const nlohmann::json& file_value,
                                          const std::string& what);

}  // namespace oe3d::evaluation
