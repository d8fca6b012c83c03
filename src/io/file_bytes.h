// Private helpers shared by the readers of src/io: whole-file reading and small text parsing.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace oe3d::io::detail {

// The whole file, or IoError ("<path>: cannot open: <reason>").
std::vector<std::uint8_t> ReadFileBytes(const std::filesystem::path& path);

// Writes `bytes` to `path` (replacing it), or IoError.
void WriteFileBytes(const std::filesystem::path& path, std::string_view bytes);

// Splits on spaces, tabs, carriage returns (and other ASCII blanks); no empty tokens.
std::vector<std::string_view> SplitBlanks(std::string_view line);

// Whole-token parses; nullopt when the token is not entirely a number of that kind.
// ParseDouble/ParseFloat accept what strtod/strtof accept (including nan and inf).
std::optional<double> ParseDouble(std::string_view token);
std::optional<float> ParseFloat(std::string_view token);
std::optional<std::uint64_t> ParseUnsigned(std::string_view token);
std::optional<std::int64_t> ParseSigned(std::string_view token);

// Shortens `text` to at most `limit` characters for an error message and replaces bytes that
// are not printable ASCII by '?', so that a binary file never puts garbage on a terminal.
std::string Printable(std::string_view text, std::size_t limit = 40);

}  // namespace oe3d::io::detail
