// Tests of the PLY reader: the three formats, every property type, skipped properties, list
// properties and other elements before and after the vertices, and bad input.
#include "oe3d/io/ply.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

PointCloud Parse(const std::string& bytes) {
    return ParsePly({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, "t.ply");
}

template <typename T>
void Put(std::string& out, T value, bool big_endian) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if (big_endian) std::reverse(bytes, bytes + sizeof(T));
    out.append(bytes, sizeof(T));
}

// Faces first, then vertices with a list property and properties of every type, then edges.
std::string MixedPly(const std::string& format) {
    const bool ascii = format == "ascii";
    const bool big = format == "binary_big_endian";
    std::string out = "ply\nformat " + format +
                      " 1.0\ncomment made by hand\nobj_info none\n"
                      "element face 2\nproperty list uchar int vertex_indices\n"
                      "element vertex 3\nproperty short quality\nproperty float x\n"
                      "property list ushort double ring\nproperty double y\nproperty uchar red\n"
                      "property int z\nproperty uchar green\nproperty float nx\nproperty float ny\n"
                      "property float nz\nproperty uchar blue\nproperty uchar alpha\n"
                      "property uint flags\n"
                      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
    if (ascii) {
        out += "3 0 1 2\n4 0 1 2 0\n";
        out += "-3 0.5 2 1.5 2.5 -1.25 10 7 20 0 0 1 30 255 4000000000\n";
        out += "7 nan 0 2 100 3 21 0 1 0 31 255 1\n";
        out += "0 1.5 1 9 0.125 12 -2 22 1 0 0 32 255 2\n";
        out += "0 1\n";
        return out;
    }
    for (const int size : {3, 4}) {
        Put<std::uint8_t>(out, static_cast<std::uint8_t>(size), big);
        for (int k = 0; k < size; ++k) Put<std::int32_t>(out, k % 3, big);
    }
    struct V {
        float x;
        std::vector<double> ring;
        double y;
        std::uint8_t r;
        std::int32_t z;
        std::uint8_t g;
        float n[3];
        std::uint8_t b;
    };
    const V vs[3] = {{0.5f, {1.5, 2.5}, -1.25, 10, 7, 20, {0, 0, 1}, 30},
                     {NAN, {}, 2, 100, 3, 21, {0, 1, 0}, 31},
                     {1.5f, {9}, 0.125, 12, -2, 22, {1, 0, 0}, 32}};
    for (const V& v : vs) {
        Put<std::int16_t>(out, -3, big);
        Put<float>(out, v.x, big);
        Put<std::uint16_t>(out, static_cast<std::uint16_t>(v.ring.size()), big);
        for (const double r : v.ring) Put<double>(out, r, big);
        Put<double>(out, v.y, big);
        Put<std::uint8_t>(out, v.r, big);
        Put<std::int32_t>(out, v.z, big);
        Put<std::uint8_t>(out, v.g, big);
        for (const float n : v.n) Put<float>(out, n, big);
        Put<std::uint8_t>(out, v.b, big);
        Put<std::uint8_t>(out, 255, big);
        Put<std::uint32_t>(out, 1, big);
    }
    Put<std::int32_t>(out, 0, big);
    Put<std::int32_t>(out, 1, big);
    return out;
}

class PlyFormatTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PlyFormatTest, ReadsVerticesAndSkipsEverythingElse) {
    const PointCloud cloud = Parse(MixedPly(GetParam()));
    ASSERT_EQ(cloud.size(), 2u);  // the second vertex has a NaN x
    EXPECT_EQ(cloud.width, 3);
    EXPECT_EQ(cloud.height, 1);
    EXPECT_EQ(cloud.points[0], Eigen::Vector3f(0.5f, -1.25f, 7));
    EXPECT_EQ(cloud.points[1], Eigen::Vector3f(1.5f, 0.125f, -2));
    ASSERT_EQ(cloud.colours.size(), 2u);
    EXPECT_EQ(cloud.colours[0], (std::array<std::uint8_t, 3>{10, 20, 30}));
    EXPECT_EQ(cloud.colours[1], (std::array<std::uint8_t, 3>{12, 22, 32}));
    ASSERT_EQ(cloud.normals.size(), 2u);
    EXPECT_EQ(cloud.normals[1], Eigen::Vector3f(1, 0, 0));
    EXPECT_TRUE(cloud.labels.empty());
}

INSTANTIATE_TEST_SUITE_P(AllFormats, PlyFormatTest,
                         ::testing::Values("ascii", "binary_little_endian", "binary_big_endian"));

TEST(Ply, MinimalAsciiWithCrlfAndFloatColours) {
    const PointCloud cloud = Parse(
        "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty float x\r\nproperty float y\r\n"
        "property float z\r\nproperty float red\r\nproperty float green\r\nproperty float blue\r\n"
        "end_header\r\n1 2 3 1.0 0.5 0\r\n4 5 6 0 0 2\r\n");
    ASSERT_EQ(cloud.size(), 2u);
    EXPECT_EQ(cloud.points[1], Eigen::Vector3f(4, 5, 6));
    EXPECT_EQ(cloud.colours[0], (std::array<std::uint8_t, 3>{255, 128, 0}));
    EXPECT_EQ(cloud.colours[1], (std::array<std::uint8_t, 3>{0, 0, 255}));  // clamped
    EXPECT_FALSE(cloud.has_normals());
}

TEST(Ply, EmptyVertexElement) {
    EXPECT_TRUE(Parse("ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n")
                    .empty());
}

TEST(Ply, LoadsFromFile) {
    testing::TempDir dir;
    const std::string text = MixedPly("binary_little_endian");
    std::ofstream(dir / "mesh.ply", std::ios::binary)
        .write(text.data(), static_cast<std::streamsize>(text.size()));
    EXPECT_EQ(LoadPly(dir / "mesh.ply").size(), 2u);
    EXPECT_THROW(LoadPly(dir / "missing.ply"), IoError);
}

void ExpectFormatError(const std::string& text, const std::string& fragment) {
    try {
        Parse(text);
        ADD_FAILURE() << "no error; expected: " << fragment;
    } catch (const FormatError& error) {
        const std::string message = error.what();
        EXPECT_EQ(message.rfind("t.ply: ", 0), 0u) << message;
        EXPECT_NE(message.find(fragment), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

TEST(PlyBadInput, Headers) {
    const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
    ExpectFormatError("", "no 'ply' line");
    ExpectFormatError("PLY\nformat ascii 1.0\n", "no 'ply' line");
    ExpectFormatError("ply\nformat ascii 1.0\nelement vertex 1\n" + xyz, "no end_header");
    ExpectFormatError("ply\nformat utf8 1.0\nend_header\n", "unknown format 'utf8'");
    ExpectFormatError("ply\nformat ascii 2.0\nend_header\n", "unsupported version '2.0'");
    ExpectFormatError("ply\nelement vertex 1\n" + xyz + "end_header\n1 2 3\n", "no format line");
    ExpectFormatError("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before");
    ExpectFormatError("ply\nformat ascii 1.0\nelement vertex -1\nend_header\n", "count '-1'");
    ExpectFormatError("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
                      "unknown property type 'float128'");
    ExpectFormatError(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int i\n"
        "end_header\n",
        "bad list property types");
    ExpectFormatError("ply\nformat ascii 1.0\nelement face 1\nend_header\n", "no vertex element");
    ExpectFormatError("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
                      "lacks x, y or z");
    ExpectFormatError("ply\nformat ascii 1.0\nmaterial shiny\nend_header\n",
                      "unknown header line 'material'");
}

TEST(PlyBadInput, DataThatDisagreesWithTheHeader) {
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n";
    ExpectFormatError(head + "1 2 3\n4 5\n", "data ends inside element 'vertex'");
    ExpectFormatError(head + "1 2 3\n4 five 6\n", "'five' in element 'vertex' is not a number");
    std::string binary = MixedPly("binary_little_endian");
    ExpectFormatError(binary.substr(0, binary.size() - 20), "data ends inside element 'vertex'");
    // Truncated inside the faces that come first.
    const std::size_t data = binary.find("end_header\n") + 11;
    ExpectFormatError(binary.substr(0, data + 10), "data ends inside element 'face'");
    // A list length that points past the end.
    std::string lying = binary;
    lying[data] = static_cast<char>(200);
    ExpectFormatError(lying, "data ends inside element");
}

TEST(PlyBadInput, AbsurdCountsAreRejectedBeforeAllocating) {
    ExpectFormatError(
        "ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n123",
        "more than the data could hold");
    ExpectFormatError(
        "ply\nformat binary_little_endian 1.0\nelement face 18446744073709551615\n"
        "property int a\nelement vertex 1\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n123",
        "data ends inside element 'face'");
    // Elements without properties hold no data whatever their count: no endless loop.
    const PointCloud cloud = Parse(
        "ply\nformat ascii 1.0\nelement nothing 18446744073709551615\nelement vertex 1\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n");
    EXPECT_EQ(cloud.size(), 1u);
}

}  // namespace
}  // namespace oe3d::io
