// Text forms of parameter values, shared by every Fields()/Set() pair (method, agent, features):
// numbers print as the shortest text that reads back to the same value, and parse strictly.
#pragma once

#include <charconv>
#include <string>
#include <string_view>

#include "oe3d/core/error.h"

namespace oe3d {

// 'text' in single quotes, for error messages.
std::string Quoted(std::string_view text);

// Shortest text that reads back to the same value: a float 0.02f prints "0.02", not the
// double expansion of the float.
std::string NumberText(double value);
std::string NumberText(float value);

// Parses all of `text` as a T; throws InvalidArgument("<what>: 'text' is not a number of the
// right kind") for an empty string, trailing characters, overflow or the wrong kind.
template <typename T>
T ParseNumber(std::string_view what, std::string_view text) {
    T value{};
    const char* end = text.data() + text.size();
    const auto result = std::from_chars(text.data(), end, value);
    if (text.empty() || result.ec != std::errc() || result.ptr != end) {
        throw InvalidArgument(std::string(what) + ": " + Quoted(text) +
                              " is not a number of the right kind");
    }
    return value;
}

}  // namespace oe3d
