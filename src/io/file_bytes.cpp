#include "file_bytes.h"

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "oe3d/core/error.h"

namespace oe3d::io::detail {

std::vector<std::uint8_t> ReadFileBytes(const std::filesystem::path& path) {
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (error || !std::filesystem::exists(status)) {
        throw IoError(path.string() + ": no such file");
    }
    if (std::filesystem::is_directory(status)) {
        throw IoError(path.string() + ": is a directory, not a file");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path.string() + ": cannot open: " + std::strerror(errno));
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size < 0) throw IoError(path.string() + ": cannot determine the file size");
    in.seekg(0, std::ios::beg);
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    if (!bytes.empty() &&
        !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) {
        throw IoError(path.string() + ": read failed");
    }
    return bytes;
}

void WriteFileBytes(const std::filesystem::path& path, std::string_view bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path.string() + ": cannot create: " + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw IoError(path.string() + ": write failed");
}

namespace {
bool IsBlank(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}
}  // namespace

std::vector<std::string_view> SplitBlanks(std::string_view line) {
    std::vector<std::string_view> tokens;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && IsBlank(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !IsBlank(line[i])) ++i;
        if (i > start) tokens.push_back(line.substr(start, i - start));
    }
    return tokens;
}

namespace {
// strtod/strtof need a terminated string; numbers in these formats are short.
constexpr std::size_t kMaxNumberLength = 64;

template <typename T, typename Parse>
std::optional<T> ParseWith(std::string_view token, Parse parse) {
    if (token.empty() || token.size() >= kMaxNumberLength) return std::nullopt;
    char buffer[kMaxNumberLength];
    std::memcpy(buffer, token.data(), token.size());
    buffer[token.size()] = '\0';
    char* end = nullptr;
    const T value = parse(buffer, &end);
    if (end != buffer + token.size()) return std::nullopt;
    return value;
}
}  // namespace

std::optional<double> ParseDouble(std::string_view token) {
    return ParseWith<double>(token, [](const char* s, char** e) { return std::strtod(s, e); });
}

std::optional<float> ParseFloat(std::string_view token) {
    return ParseWith<float>(token, [](const char* s, char** e) { return std::strtof(s, e); });
}

std::optional<std::uint64_t> ParseUnsigned(std::string_view token) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    std::uint64_t value = 0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size() || token.empty()) {
        return std::nullopt;
    }
    return value;
}

std::optional<std::int64_t> ParseSigned(std::string_view token) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    std::int64_t value = 0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size() || token.empty()) {
        return std::nullopt;
    }
    return value;
}

std::string Printable(std::string_view text, std::size_t limit) {
    std::string out;
    for (std::size_t i = 0; i < text.size() && i < limit; ++i) {
        const char c = text[i];
        out += (c >= 0x20 && c < 0x7f) ? c : '?';
    }
    if (text.size() > limit) out += "...";
    return out;
}

}  // namespace oe3d::io::detail
