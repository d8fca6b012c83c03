// Runs the built `oe3d` program (OE3D_CLI_PATH) as a user would, in a fresh temporary folder,
// and keeps its exit code, standard output and standard error (not a terminal: a file).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "test_data.h"

namespace oe3d::testing {

struct CliResult {
    int code = -1;
    std::string out;
    std::string err;
};

inline std::string Slurp(const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(file), {}};
}

inline std::string Quote(const std::string& text) {
    std::string quoted = "'";
    for (const char c : text) {
        if (c == '\'') {
            quoted += "'\\''";
        } else {
            quoted += c;
        }
    }
    quoted += '\'';
    return quoted;
}

// The lines of `text` that contain `needle`.
inline std::vector<std::string> LinesWith(const std::string& text, const std::string& needle) {
    std::vector<std::string> lines;
    std::size_t start = 0;
    while (start < text.size()) {
        const auto end = text.find('\n', start);
        const std::string line =
            text.substr(start, end == std::string::npos ? std::string::npos : end - start);
        if (line.find(needle) != std::string::npos) lines.push_back(line);
        if (end == std::string::npos) break;
        start = end + 1;
    }
    return lines;
}

class Cli : public ::testing::Test {
  protected:
    CliResult Run(const std::vector<std::string>& args) {
        std::string command = Quote(OE3D_CLI_PATH);
        for (const auto& arg : args) {
            command += ' ';
            command += Quote(arg);
        }
        const auto out = dir_ / "stdout";
        const auto err = dir_ / "stderr";
        command += " > ";
        command += Quote(out.string());
        command += " 2> ";
        command += Quote(err.string());
        command += " < /dev/null";
        const int status = std::system(command.c_str());
        CliResult result;
        result.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        result.out = Slurp(out);
        result.err = Slurp(err);
        return result;
    }

    static void ExpectOneLineError(const CliResult& result, int code, const std::string& needle) {
        EXPECT_EQ(result.code, code) << result.err;
        ASSERT_FALSE(result.err.empty());
        EXPECT_EQ(result.err.find('\n'), result.err.size() - 1) << result.err;
        EXPECT_NE(result.err.find(needle), std::string::npos) << result.err;
    }

    static std::string View(const std::filesystem::path& data, const std::string& category, int i) {
        return (data / category / (category + "_" + std::to_string(i) + ".pcd")).string();
    }

    TempDir dir_;
};

}  // namespace oe3d::testing
