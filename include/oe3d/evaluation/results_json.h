// Result files: every evaluation makes one JSON object per method with its kind ("crossval" or
// "open-ended"), the method, every parameter and seed, per-fold / per-run numbers and their
// summaries. A result file is {"format_version": 1, "results": [object, ...]} whatever the
// number of methods (WriteResultFile); files written before that rule may hold one bare result
// object, and the readers (ResultObjects, ReadResultFile) take both shapes.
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
// Every field of params.Fields() as text, the feature fields those of params.Extraction() (what
// the agent's views are extracted with: esf "true" for method esf or esf_weight > 0).
nlohmann::json ParamsJson(const learning::AgentParams& params);

// The one shape of a result file: {"format_version", "results": [...]}.
nlohmann::json ResultFile(std::vector<nlohmann::json> results);
// Writes ResultFile(results) to `file` atomically (WriteJson).
void WriteResultFile(const std::filesystem::path& file, std::vector<nlohmann::json> results);

// The result objects of a file: the members of its "results" array, or the object itself (the
// older one-result shape). FormatError naming `what` when a result has no "kind", or the file or
// a result has another format version.
std::vector<nlohmann::json> ResultObjects(const nlohmann::json& file_value,
                                          const std::string& what);
// ResultObjects(ReadJson(file), file).
std::vector<nlohmann::json> ReadResultFile(const std::filesystem::path& file);

}  // namespace oe3d::evaluation
