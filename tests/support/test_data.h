// Where tests and benchmarks find the shared real data (../shared/data by default).
//
// Tests call OE3D_DATA_OR_SKIP(path) which yields the absolute path of a file or folder under
// the data root, or reports SKIPPED naming the path it looked in. With OE3D_REQUIRE_DATA=1 (as
// CI sets it) a missing path fails the test instead.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

namespace oe3d::testing {

// OE3D_DATA_DIR, else ../shared/data relative to the source tree (OE3D_SOURCE_DIR), else
// relative to the working directory.
std::filesystem::path DataRoot();

// The full path of `relative` under DataRoot(), or nullopt when it does not exist.
std::optional<std::filesystem::path> FindData(const std::string& relative);

bool DataRequired();

// A fresh, empty temporary folder, removed when the object goes out of scope.
class TempDir {
  public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  private:
    std::filesystem::path path_;
};

}  // namespace oe3d::testing

// In a TEST body: `const auto path = OE3D_DATA_OR_SKIP("restaurant20");`
#define OE3D_DATA_OR_SKIP(relative)                                                     \
    __extension__({                                                                     \
        auto found_ = ::oe3d::testing::FindData(relative);                              \
        if (!found_) {                                                                  \
            const auto looked_ = (::oe3d::testing::DataRoot() / (relative)).string();   \
            if (::oe3d::testing::DataRequired()) {                                      \
                GTEST_FAIL() << "OE3D_REQUIRE_DATA=1 but data is missing: " << looked_; \
            }                                                                           \
            GTEST_SKIP() << "data not found: " << looked_ << " (set OE3D_DATA_DIR)";    \
        }                                                                               \
        *found_;                                                                        \
    })
