#include "test_data.h"

#include <unistd.h>
#include <atomic>
#include <cstdlib>
#include <random>

namespace oe3d::testing {

std::filesystem::path DataRoot() {
    if (const char* dir = std::getenv("OE3D_DATA_DIR"); dir && *dir) return dir;
    if (const char* source = std::getenv("OE3D_SOURCE_DIR"); source && *source) {
        return std::filesystem::path(source) / ".." / "shared" / "data";
    }
    return std::filesystem::path("..") / "shared" / "data";
}

std::optional<std::filesystem::path> FindData(const std::string& relative) {
    auto path = DataRoot() / relative;
    std::error_code error;
    if (!std::filesystem::exists(path, error)) return std::nullopt;
    return std::filesystem::weakly_canonical(path, error);
}

bool DataRequired() {
    const char* value = std::getenv("OE3D_REQUIRE_DATA");
    return value && std::string(value) == "1";
}

TempDir::TempDir() {
    static std::atomic<int> counter{0};
    const auto base = std::filesystem::temp_directory_path();
    path_ = base / ("oe3d-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
    std::error_code error;
    std::filesystem::remove_all(path_, error);
}

}  // namespace oe3d::testing
