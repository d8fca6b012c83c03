#include "oe3d/io/cloud_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "oe3d/core/error.h"
#include "oe3d/io/pcd.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

TEST(CloudFile, ChoosesTheReaderByExtensionIgnoringCase) {
    testing::TempDir dir;
    PointCloud cloud;
    cloud.points = {{1, 2, 3}, {4, 5, 6}};
    cloud.width = 2;
    SavePcd(dir / "a.PCD", cloud);
    EXPECT_EQ(LoadCloud(dir / "a.PCD").points, cloud.points);
    std::ofstream(dir / "b.Ply") << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                    "property float y\nproperty float z\nend_header\n7 8 9\n";
    EXPECT_EQ(LoadCloud(dir / "b.Ply").points[0], Eigen::Vector3f(7, 8, 9));
    EXPECT_TRUE(IsCloudFile("x/y.pLy"));
    EXPECT_FALSE(IsCloudFile("x/y.txt"));
    EXPECT_FALSE(IsCloudFile("x/pcd"));
}

TEST(CloudFile, OtherExtensionsAreInvalidInput) {
    testing::TempDir dir;
    std::ofstream(dir / "c.obj") << "v 1 2 3\n";
    EXPECT_THROW(LoadCloud(dir / "c.obj"), InvalidInput);
    EXPECT_THROW(LoadCloud(dir / "noextension"), InvalidInput);
    EXPECT_THROW(LoadCloud(dir / "missing.pcd"), IoError);
    // A PLY file named .pcd is a format error naming the file, not a crash.
    std::ofstream(dir / "d.pcd") << "ply\nformat ascii 1.0\n";
    EXPECT_THROW(LoadCloud(dir / "d.pcd"), FormatError);
}

}  // namespace
}  // namespace oe3d::io
