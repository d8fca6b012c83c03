// LoadPcd against the reference implementation: pcl::io::loadPCDFile must give the same finite
// points (bit for bit, in the same order), colours, labels, image coordinates, grid indices
// and viewpoint on every real fixture and on one view of each restaurant20 category.
// Built only with -DOE3D_WITH_PCL_TESTS=ON; the library itself never links PCL.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "oe3d/io/dataset.h"
#include "oe3d/io/pcd.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

// PCL's PCLPointCloud2 turned into our contract (finite points only), by reading its raw
// field bytes through PCL's own field table.
PointCloud FromPcl(const std::filesystem::path& path) {
    pcl::PCLPointCloud2 blob;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    if (pcl::io::loadPCDFile(path.string(), blob, origin, orientation) != 0) {
        ADD_FAILURE() << "PCL cannot read " << path;
        return {};
    }
    auto find = [&](const std::string& name) -> const pcl::PCLPointField* {
        for (const auto& field : blob.fields) {
            if (field.name == name) return &field;
        }
        return nullptr;
    };
    auto as_double = [&](const pcl::PCLPointField* field, std::size_t i) {
        const std::uint8_t* p = blob.data.data() + i * blob.point_step + field->offset;
        switch (field->datatype) {
            case pcl::PCLPointField::FLOAT32: {
                float v;
                std::memcpy(&v, p, 4);
                return static_cast<double>(v);
            }
            case pcl::PCLPointField::FLOAT64: {
                double v;
                std::memcpy(&v, p, 8);
                return v;
            }
            case pcl::PCLPointField::UINT32: {
                std::uint32_t v;
                std::memcpy(&v, p, 4);
                return static_cast<double>(v);
            }
            default:
                ADD_FAILURE() << "unexpected datatype in " << path;
                return 0.0;
        }
    };
    const auto* x = find("x");
    const auto* y = find("y");
    const auto* z = find("z");
    const auto* rgb = find("rgb") ? find("rgb") : find("rgba");
    const auto* label = find("label");
    const auto* imx = find("imX");
    const auto* imy = find("imY");
    PointCloud cloud;
    cloud.width = static_cast<int>(blob.width);
    cloud.height = static_cast<int>(blob.height);
    cloud.sensor_origin = origin.head<3>();
    cloud.sensor_orientation = orientation;
    const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3f p(static_cast<float>(as_double(x, i)),
                                static_cast<float>(as_double(y, i)),
                                static_cast<float>(as_double(z, i)));
        if (!p.allFinite()) continue;
        cloud.points.push_back(p);
        if (rgb) {
            std::uint32_t bits;
            std::memcpy(&bits, blob.data.data() + i * blob.point_step + rgb->offset, 4);
            cloud.colours.push_back({static_cast<std::uint8_t>(bits >> 16),
                                     static_cast<std::uint8_t>(bits >> 8),
                                     static_cast<std::uint8_t>(bits)});
        }
        if (label) cloud.labels.push_back(static_cast<std::uint32_t>(as_double(label, i)));
        if (imx && imy) {
            cloud.image_coords.emplace_back(static_cast<int>(std::lround(as_double(imx, i))),
                                            static_cast<int>(std::lround(as_double(imy, i))));
        }
        if (blob.height > 1) cloud.pixel.push_back(static_cast<std::int32_t>(i));
    }
    return cloud;
}

void ExpectSameAsPcl(const std::filesystem::path& path) {
    SCOPED_TRACE(path.string());
    const PointCloud ours = LoadPcd(path);
    const PointCloud pcl = FromPcl(path);
    ASSERT_EQ(ours.size(), pcl.size());
    ASSERT_GT(ours.size(), 0u);
    for (std::size_t i = 0; i < ours.size(); ++i) {
        ASSERT_EQ(std::memcmp(ours.points[i].data(), pcl.points[i].data(), 12), 0) << "point " << i;
    }
    EXPECT_EQ(ours.colours, pcl.colours);
    EXPECT_EQ(ours.labels, pcl.labels);
    EXPECT_EQ(ours.image_coords, pcl.image_coords);
    EXPECT_EQ(ours.pixel, pcl.pixel);
    EXPECT_EQ(ours.width, pcl.width);
    EXPECT_EQ(ours.height, pcl.height);
    EXPECT_EQ(ours.sensor_origin, pcl.sensor_origin);
    EXPECT_EQ(ours.sensor_orientation.coeffs(), pcl.sensor_orientation.coeffs());
}

TEST(PcdAgainstPcl, EveryFixture) {
    int files = 0;
    for (const char* folder : {"fixtures/objects", "fixtures/scenes"}) {
        const auto dir = OE3D_DATA_OR_SKIP(folder);
        for (const auto& entry : std::filesystem::directory_iterator(dir)) {
            if (entry.path().extension() != ".pcd") continue;
            ExpectSameAsPcl(entry.path());
            ++files;
        }
    }
    EXPECT_GE(files, 11);
}

TEST(PcdAgainstPcl, OneViewPerRestaurant20Category) {
    const Dataset dataset = LoadDataset(OE3D_DATA_OR_SKIP("restaurant20"));
    ASSERT_EQ(dataset.views.size(), 1200u);
    for (std::size_t i = 0; i < dataset.views.size(); i += 60) {
        ExpectSameAsPcl(dataset.views[i + (i / 60) % 60].path);  // a different index each time
    }
}

TEST(PcdAgainstPcl, FilesWeWriteReadTheSameInPcl) {
    const PointCloud cloud = LoadPcd(OE3D_DATA_OR_SKIP("fixtures/objects/milk_color.pcd"));
    testing::TempDir dir;
    for (const auto encoding :
         {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
        SavePcd(dir / "copy.pcd", cloud, encoding);
        ExpectSameAsPcl(dir / "copy.pcd");
        EXPECT_EQ(FromPcl(dir / "copy.pcd").points, cloud.points);
    }
}

TEST(PcdAgainstPcl, FilesPclWritesReadTheSameInOurs) {
    const auto source = OE3D_DATA_OR_SKIP("fixtures/scenes/mosd_test43.pcd");
    pcl::PCLPointCloud2 blob;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    ASSERT_EQ(pcl::io::loadPCDFile(source.string(), blob, origin, orientation), 0);
    testing::TempDir dir;
    pcl::PCDWriter writer;
    ASSERT_EQ(writer.writeASCII((dir / "a.pcd").string(), blob, origin, orientation), 0);
    ASSERT_EQ(writer.writeBinary((dir / "b.pcd").string(), blob, origin, orientation), 0);
    ASSERT_EQ(writer.writeBinaryCompressed((dir / "c.pcd").string(), blob, origin, orientation), 0);
    const PointCloud original = LoadPcd(source);
    for (const char* name : {"a.pcd", "b.pcd", "c.pcd"}) {
        ExpectSameAsPcl(dir / name);
        const PointCloud copy = LoadPcd(dir / name);
        EXPECT_EQ(copy.labels, original.labels) << name;
        EXPECT_EQ(copy.colours, original.colours) << name;
    }
    // Binary and compressed copies are exact; ascii keeps PCL's printed precision only.
    EXPECT_EQ(LoadPcd(dir / "b.pcd").points, original.points);
    EXPECT_EQ(LoadPcd(dir / "c.pcd").points, original.points);
}

}  // namespace
}  // namespace oe3d::io
