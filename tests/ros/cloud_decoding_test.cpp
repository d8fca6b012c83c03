#include "cloud_decoding.h"

#include <gtest/gtest.h>

#include <cstring>

#include "oe3d/io/cloud_file.h"
#include "oe3d/scene/segmentation.h"
#include "test_data.h"

namespace oe3d::ros_node {
namespace {

CloudProblem ProblemOf(const EncodedCloud& cloud) {
    try {
        DecodeCloud(cloud.layout, cloud.data.data(), cloud.data.size());
    } catch (const BadCloud& bad) {
        EXPECT_EQ(std::string(bad.what()).find('\n'), std::string::npos) << bad.what();
        return bad.problem();
    }
    return CloudProblem::kNone;
}

// A 4 x 3 organized cloud with one NaN pixel, in the Kinect layout.
io::PointCloud Small() {
    io::PointCloud cloud;
    cloud.width = 4;
    cloud.height = 3;
    for (int p = 0; p < 12; ++p) {
        if (p == 5) continue;
        const float f = static_cast<float>(p);
        cloud.points.emplace_back(0.1f * f, -0.2f * f, 1.0f + 0.01f * f);
        cloud.colours.push_back({static_cast<std::uint8_t>(p), static_cast<std::uint8_t>(100 + p),
                                 static_cast<std::uint8_t>(200 + p)});
        cloud.pixel.push_back(p);
    }
    return cloud;
}

void ExpectSameCloud(const io::PointCloud& a, const io::PointCloud& b) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.colours, b.colours);
    EXPECT_EQ(a.pixel, b.pixel);
}

TEST(CloudDecoding, RoundTripsAnOrganizedCloud) {
    const io::PointCloud cloud = Small();
    const EncodedCloud encoded = EncodeCloud(cloud);
    EXPECT_EQ(encoded.layout.point_step, 32u);
    EXPECT_EQ(encoded.data.size(), 12u * 32u);
    ExpectSameCloud(DecodeCloud(encoded.layout, encoded.data.data(), encoded.data.size()), cloud);
}

TEST(CloudDecoding, ReadsRgbaAsUint32AtAnyOffset) {
    const io::PointCloud cloud = Small();
    EncodedCloud encoded = EncodeCloud(cloud);
    // rgba as UINT32, x and z swapped in the record.
    for (auto& field : encoded.layout.fields) {
        if (field.name == "rgb") {
            field.name = "rgba";
            field.datatype = static_cast<std::uint8_t>(FieldType::kUint32);
        } else if (field.name == "x") {
            field.offset = 8;
        } else if (field.name == "z") {
            field.offset = 0;
        }
    }
    for (std::size_t i = 0; i < encoded.data.size(); i += 32) {
        std::uint8_t* p = encoded.data.data() + i;
        std::uint8_t x[4];
        std::memcpy(x, p, 4);
        std::memcpy(p, p + 8, 4);
        std::memcpy(p + 8, x, 4);
    }
    ExpectSameCloud(DecodeCloud(encoded.layout, encoded.data.data(), encoded.data.size()), cloud);
}

TEST(CloudDecoding, EveryBadCloudHasItsProblem) {
    const EncodedCloud good = EncodeCloud(Small());
    ASSERT_EQ(ProblemOf(good), CloudProblem::kNone);
    for (CloudProblem p :
         {CloudProblem::kEmpty, CloudProblem::kEncoding, CloudProblem::kFieldLayout,
          CloudProblem::kUnorganized, CloudProblem::kNoColour, CloudProblem::kNoFinitePoints}) {
        EXPECT_EQ(ProblemOf(MakeBadCloud(good, p)), p) << ProblemName(p);
    }
    EXPECT_THROW(MakeBadCloud(good, CloudProblem::kNone), InvalidArgument);

    EncodedCloud big_endian = good;
    big_endian.layout.is_bigendian = true;
    EXPECT_EQ(ProblemOf(big_endian), CloudProblem::kEncoding);
    EncodedCloud short_rows = good;
    short_rows.layout.row_step = 31 * 4;
    EXPECT_EQ(ProblemOf(short_rows), CloudProblem::kEncoding);
    EncodedCloud beyond = good;
    beyond.layout.fields[3].offset = 30;  // rgb's 4 bytes past point_step 32
    EXPECT_EQ(ProblemOf(beyond), CloudProblem::kFieldLayout);
    EncodedCloud no_z = good;
    no_z.layout.fields.erase(no_z.layout.fields.begin() + 2);
    EXPECT_EQ(ProblemOf(no_z), CloudProblem::kFieldLayout);
    EncodedCloud separate_channels = good;  // r, g, b as three UINT8 fields
    separate_channels.layout.fields[3] = {"r", 16, static_cast<std::uint8_t>(FieldType::kUint8), 1};
    separate_channels.layout.fields.push_back(
        {"g", 17, static_cast<std::uint8_t>(FieldType::kUint8), 1});
    separate_channels.layout.fields.push_back(
        {"b", 18, static_cast<std::uint8_t>(FieldType::kUint8), 1});
    EXPECT_EQ(ProblemOf(separate_channels), CloudProblem::kNoColour);
    EncodedCloud rgb8 = good;
    rgb8.layout.fields[3].datatype = static_cast<std::uint8_t>(FieldType::kUint8);
    rgb8.layout.fields[3].count = 4;
    EXPECT_EQ(ProblemOf(rgb8), CloudProblem::kFieldLayout);
}

TEST(CloudDecoding, UnorganizedCloudsAreNotEncoded) {
    io::PointCloud cloud = Small();
    cloud.height = 1;
    cloud.width = 11;
    EXPECT_THROW(EncodeCloud(cloud), InvalidInput);
}

// A scene file published as a driver would publish it decodes to the points LoadCloud reads
// from the file, and segments to the same objects.
TEST(CloudDecoding, ASceneDecodesAndSegmentsAsItsFile) {
    const auto path = OE3D_DATA_OR_SKIP("mosd_learn/learn36.pcd");
    const io::PointCloud file = io::LoadCloud(path);
    const EncodedCloud encoded = EncodeCloudFile(path);
    EXPECT_EQ(encoded.layout.width, 640u);
    EXPECT_EQ(encoded.layout.height, 480u);
    const io::PointCloud decoded =
        DecodeCloud(encoded.layout, encoded.data.data(), encoded.data.size());
    ExpectSameCloud(decoded, file);
    const scene::SegmentationParams params;
    const auto a = scene::SegmentTableTop(file, params);
    const auto b = scene::SegmentTableTop(decoded, params);
    ASSERT_EQ(a.objects.size(), b.objects.size());
    ASSERT_GT(a.objects.size(), 0u);
    for (std::size_t o = 0; o < a.objects.size(); ++o) {
        EXPECT_EQ(a.objects[o].indices, b.objects[o].indices);
    }
    for (CloudProblem p :
         {CloudProblem::kEmpty, CloudProblem::kEncoding, CloudProblem::kFieldLayout,
          CloudProblem::kUnorganized, CloudProblem::kNoColour, CloudProblem::kNoFinitePoints}) {
        EXPECT_EQ(ProblemOf(MakeBadCloud(encoded, p)), p) << ProblemName(p);
    }
}

}  // namespace
}  // namespace oe3d::ros_node
