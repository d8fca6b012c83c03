// Tests of the PCD reader and writer: round trips, every encoding and field layout written by
// hand, the real fixtures (golden numbers cross-checked against PCL in pcl/pcd_pcl_test.cpp),
// and every kind of bad input.
#include "oe3d/io/pcd.h"

#include <gtest/gtest.h>
#include <liblzf/lzf.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

using testing::TempDir;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

PointCloud Parse(const std::string& bytes, const std::string& name = "test.pcd") {
    return ParsePcd({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, name);
}

// A PCD field for the hand-written files below.
struct Spec {
    std::string name;
    char type;
    int size;
    int count = 1;
};

// Appends `value` encoded as `type`/`size` (host order, as PCD binary data is).
void AppendValue(std::string& out, double value, char type, int size) {
    auto put = [&](auto v) { out.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
    if (type == 'F') {
        if (size == 4)
            put(static_cast<float>(value));
        else
            put(value);
    } else if (type == 'U') {
        if (size == 1) put(static_cast<std::uint8_t>(value));
        if (size == 2) put(static_cast<std::uint16_t>(value));
        if (size == 4) put(static_cast<std::uint32_t>(value));
        if (size == 8) put(static_cast<std::uint64_t>(value));
    } else {
        if (size == 1) put(static_cast<std::int8_t>(value));
        if (size == 2) put(static_cast<std::int16_t>(value));
        if (size == 4) put(static_cast<std::int32_t>(value));
        if (size == 8) put(static_cast<std::int64_t>(value));
    }
}

std::string ValueText(double value, char type) {
    if (std::isnan(value)) return "nan";
    if (type != 'F') return std::to_string(static_cast<long long>(value));
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.17g", value);
    return buffer;
}

// A PCD file with the given fields; values[point][element] over all fields' elements in order.
std::string MakePcd(const std::vector<Spec>& specs, const std::vector<std::vector<double>>& values,
                    const std::string& data, int width = -1, int height = 1,
                    const std::string& extra_header = "") {
    const int n = static_cast<int>(values.size());
    std::string out = "# .PCD v0.7\nVERSION 0.7\nFIELDS";
    for (const auto& s : specs) out += " " + s.name;
    out += "\nSIZE";
    for (const auto& s : specs) out += " " + std::to_string(s.size);
    out += "\nTYPE";
    for (const auto& s : specs) out += std::string(" ") + s.type;
    out += "\nCOUNT";
    for (const auto& s : specs) out += " " + std::to_string(s.count);
    out += "\nWIDTH " + std::to_string(width < 0 ? n : width) + "\nHEIGHT " +
           std::to_string(height) + "\n" + extra_header + "POINTS " + std::to_string(n) +
           "\nDATA " + data + "\n";
    if (data == "ascii") {
        for (const auto& row : values) {
            std::size_t e = 0;
            for (const auto& s : specs) {
                for (int c = 0; c < s.count; ++c) out += ValueText(row[e++], s.type) + " ";
            }
            out += "\n";
        }
    } else if (data == "binary") {
        for (const auto& row : values) {
            std::size_t e = 0;
            for (const auto& s : specs) {
                for (int c = 0; c < s.count; ++c) AppendValue(out, row[e++], s.type, s.size);
            }
        }
    } else {  // binary_compressed: field-major, padding fields "_" left out
        std::string raw;
        std::size_t first = 0;
        for (const auto& s : specs) {
            if (s.name != "_") {
                for (const auto& row : values) {
                    for (int c = 0; c < s.count; ++c)
                        AppendValue(raw, row[first + c], s.type, s.size);
                }
            }
            first += static_cast<std::size_t>(s.count);
        }
        std::string packed(raw.size() * 2 + 64, '\0');
        const unsigned int size =
            raw.empty() ? 0
                        : lzf_compress(raw.data(), static_cast<unsigned int>(raw.size()),
                                       packed.data(), static_cast<unsigned int>(packed.size()));
        const auto compressed = static_cast<std::uint32_t>(size);
        const auto uncompressed = static_cast<std::uint32_t>(raw.size());
        out.append(reinterpret_cast<const char*>(&compressed), 4);
        out.append(reinterpret_cast<const char*>(&uncompressed), 4);
        out.append(packed.data(), size);
    }
    return out;
}

PointCloud RandomCloud(std::uint64_t seed, std::size_t n, bool colour, bool normals, bool labels) {
    Rng rng(seed);
    auto uniform = [&] { return static_cast<float>(rng.Uniform() * 2.0 - 1.0); };
    PointCloud cloud;
    for (std::size_t i = 0; i < n; ++i) {
        cloud.points.emplace_back(uniform(), uniform() * 1e-3f, uniform() * 1e4f);
        if (colour) {
            cloud.colours.push_back({static_cast<std::uint8_t>(rng.Below(256)),
                                     static_cast<std::uint8_t>(rng.Below(256)),
                                     static_cast<std::uint8_t>(rng.Below(256))});
        }
        if (normals) cloud.normals.emplace_back(uniform(), uniform(), uniform());
        if (labels) {
            cloud.labels.push_back(static_cast<std::uint32_t>(rng.Next()));
            cloud.image_coords.emplace_back(static_cast<int>(rng.Below(640)),
                                            static_cast<int>(rng.Below(480)));
        }
    }
    cloud.width = static_cast<int>(n);
    return cloud;
}

void ExpectSameCloud(const PointCloud& a, const PointCloud& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.points[i], b.points[i]) << "point " << i;
    }
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.colours, b.colours);
    EXPECT_EQ(a.labels, b.labels);
    EXPECT_EQ(a.image_coords, b.image_coords);
    EXPECT_EQ(a.pixel, b.pixel);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.sensor_origin, b.sensor_origin);
    EXPECT_EQ(a.sensor_orientation.coeffs(), b.sensor_orientation.coeffs());
}

class PcdEncodingTest : public ::testing::TestWithParam<PcdEncoding> {};

TEST_P(PcdEncodingTest, RoundTripsEveryAttributeExactly) {
    TempDir dir;
    for (int variant = 0; variant < 4; ++variant) {
        PointCloud cloud = RandomCloud(static_cast<std::uint64_t>(variant) + 7, 500, variant & 1,
                                       variant & 2, variant == 3);
        cloud.sensor_origin = {0.5f, -1.25f, 3.0f};
        cloud.sensor_orientation = Eigen::Quaternionf(0.5f, 0.5f, -0.5f, 0.5f);
        const auto path = dir / ("cloud" + std::to_string(variant) + ".pcd");
        SavePcd(path, cloud, GetParam());
        ExpectSameCloud(cloud, LoadPcd(path));
    }
}

TEST_P(PcdEncodingTest, RoundTripsAnOrganizedCloudWithItsPixels) {
    TempDir dir;
    PointCloud cloud = RandomCloud(3, 7, true, false, false);
    cloud.width = 4;
    cloud.height = 3;
    cloud.pixel = {0, 2, 3, 5, 8, 10, 11};  // the other five cells were NaN
    SavePcd(dir / "organized.pcd", cloud, GetParam());
    const PointCloud loaded = LoadPcd(dir / "organized.pcd");
    EXPECT_TRUE(loaded.organized());
    ExpectSameCloud(cloud, loaded);
}

TEST_P(PcdEncodingTest, RoundTripsAnEmptyCloud) {
    TempDir dir;
    SavePcd(dir / "empty.pcd", PointCloud{}, GetParam());
    EXPECT_TRUE(LoadPcd(dir / "empty.pcd").empty());
}

// Every field kind in an unusual order and with unusual types, a padding field "_", an unknown
// multi-element field: the reader must pick the right bytes in each of the three encodings.
TEST_P(PcdEncodingTest, ReadsAnyFieldOrderTypeAndCount) {
    const char* data = GetParam() == PcdEncoding::kAscii    ? "ascii"
                       : GetParam() == PcdEncoding::kBinary ? "binary"
                                                            : "binary_compressed";
    const std::vector<Spec> specs = {
        {"label", 'U', 2},        {"_", 'U', 1, 3},     {"z", 'F', 8},
        {"imY", 'I', 4},          {"x", 'F', 4},        {"rgba", 'U', 4},
        {"intensity", 'F', 4, 5}, {"y", 'I', 2},        {"normal_x", 'F', 4},
        {"imX", 'F', 4},          {"normal_y", 'F', 8}, {"normal_z", 'I', 1}};
    std::vector<std::vector<double>> values;
    for (int i = 0; i < 6; ++i) {
        const double rgba =
            static_cast<double>((0xffu << 24) | (static_cast<unsigned>(10 * i) << 16) |
                                (static_cast<unsigned>(20 + i) << 8) | 200u);
        values.push_back({static_cast<double>(1000 + i), 9, 9, 9, 0.125 * i,
                          static_cast<double>(50 + i), i == 2 ? kNan : -0.5 * i, rgba, 1, 2, 3, 4,
                          5, static_cast<double>(-7 * i), 0.25, static_cast<double>(60 + i), -0.75,
                          static_cast<double>(i - 3)});
    }
    const PointCloud cloud = Parse(MakePcd(specs, values, data));
    ASSERT_EQ(cloud.size(), 5u);  // point 2 has a NaN x
    EXPECT_FALSE(cloud.organized());
    EXPECT_TRUE(cloud.pixel.empty());
    int k = 0;
    for (int i = 0; i < 6; ++i) {
        if (i == 2) continue;
        const auto u = static_cast<std::size_t>(k++);
        EXPECT_EQ(cloud.points[u],
                  Eigen::Vector3f(-0.5f * static_cast<float>(i), static_cast<float>(-7 * i),
                                  0.125f * static_cast<float>(i)));
        EXPECT_EQ(cloud.labels[u], static_cast<std::uint32_t>(1000 + i));
        const std::array<std::uint8_t, 3> rgb = {static_cast<std::uint8_t>(10 * i),
                                                 static_cast<std::uint8_t>(20 + i), 200};
        EXPECT_EQ(cloud.colours[u], rgb);
        EXPECT_EQ(cloud.normals[u], Eigen::Vector3f(0.25f, -0.75f, static_cast<float>(i - 3)));
        EXPECT_EQ(cloud.image_coords[u], Eigen::Vector2i(60 + i, 50 + i));
    }
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PcdEncodingTest,
                         ::testing::Values(PcdEncoding::kAscii, PcdEncoding::kBinary,
                                           PcdEncoding::kBinaryCompressed));

TEST(Pcd, ReadsEveryIntegerTypeAsCoordinates) {
    for (const char type : {'I', 'U'}) {
        for (const int size : {1, 2, 4, 8}) {
            for (const char* data : {"ascii", "binary", "binary_compressed"}) {
                const std::vector<Spec> specs = {
                    {"x", type, size}, {"y", type, size}, {"z", type, size}};
                const PointCloud cloud = Parse(MakePcd(specs, {{1, 2, 3}, {100, 0, 7}}, data));
                ASSERT_EQ(cloud.size(), 2u) << type << size << data;
                EXPECT_EQ(cloud.points[1], Eigen::Vector3f(100, 0, 7)) << type << size << data;
            }
        }
    }
}

TEST(Pcd, OrganizedCloudKeepsGridIndicesOfFinitePoints) {
    std::vector<std::vector<double>> values;
    for (int i = 0; i < 12; ++i) {
        const bool hole = i % 3 == 1;
        values.push_back({hole ? kNan : i, hole ? kNan : 1.0, i % 5 == 0 ? INFINITY : 2.0});
    }
    for (const char* data : {"ascii", "binary", "binary_compressed"}) {
        const PointCloud cloud =
            Parse(MakePcd({{"x", 'F', 4}, {"y", 'F', 4}, {"z", 'F', 4}}, values, data, 4, 3));
        EXPECT_EQ(cloud.width, 4);
        EXPECT_EQ(cloud.height, 3);
        EXPECT_EQ(cloud.pixel, (std::vector<std::int32_t>{2, 3, 6, 8, 9, 11})) << data;
        ASSERT_EQ(cloud.size(), 6u);
        EXPECT_EQ(cloud.points[3], Eigen::Vector3f(8, 1, 2));
    }
}

TEST(Pcd, NanOnlyCloudLoadsEmpty) {
    const PointCloud cloud =
        Parse(MakePcd({{"x", 'F', 4}, {"y", 'F', 4}, {"z", 'F', 4}, {"rgb", 'F', 4}},
                      {{kNan, kNan, kNan, 0}, {kNan, 1, 1, 0}}, "binary"));
    EXPECT_TRUE(cloud.empty());
    EXPECT_TRUE(cloud.colours.empty());
}

TEST(Pcd, HeaderInAnyOrderWithCommentsBlankLinesAndCrlf) {
    std::string text =
        "# a comment\r\n\r\nWIDTH 2\r\nVIEWPOINT 1 2 3 0 1 0 0\r\n# another\r\nFIELDS x y z\r\n"
        "COUNT 1 1 1\r\nTYPE F F F\r\nSIZE 4 4 4\r\nPOINTS 2\r\nHEIGHT 1\r\nDATA ascii\r\n"
        "1 2 3\r\n\r\n4 5 6\r\n";
    const PointCloud cloud = Parse(text);
    ASSERT_EQ(cloud.size(), 2u);
    EXPECT_EQ(cloud.points[1], Eigen::Vector3f(4, 5, 6));
    EXPECT_EQ(cloud.sensor_origin, Eigen::Vector3f(1, 2, 3));
    EXPECT_EQ(cloud.sensor_orientation.coeffs(), Eigen::Vector4f(1, 0, 0, 0));  // x y z w
    // No VERSION, COUNT or HEIGHT, as in the Washington RGB-D files; WIDTH from POINTS.
    const PointCloud minimal =
        Parse("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n7 8 9");
    ASSERT_EQ(minimal.size(), 1u);
    EXPECT_EQ(minimal.width, 1);
    EXPECT_EQ(minimal.height, 1);
}

TEST(Pcd, AsciiPackedFloatRgbKeepsItsBits) {
    // The Washington RGB-D files write rgb as the float whose bits are 0x00rrggbb.
    const PointCloud cloud = Parse(
        "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n"
        "-0.0077637597 0.73799998 0.028467119 4.5107335e-39\n");
    ASSERT_EQ(cloud.size(), 1u);
    EXPECT_EQ(cloud.colours[0], (std::array<std::uint8_t, 3>{49, 30, 23}));
    EXPECT_EQ(cloud.points[0].x(), -0.0077637597f);
    // The packed value as integer text, under TYPE F (older writers) and TYPE U (PCL 1.13).
    for (const char* type : {"F", "U"}) {
        const PointCloud integer =
            Parse(std::string("FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F ") + type +
                  "\nWIDTH 1\nDATA ascii\n1 2 3 4278850590\n");
        EXPECT_EQ(integer.colours[0], (std::array<std::uint8_t, 3>{10, 20, 30})) << type;
    }
}

// --- Bad input -------------------------------------------------------------------------------

// Parses `text` expecting a FormatError whose one-line message names the file and contains
// `fragment`.
void ExpectFormatError(const std::string& text, const std::string& fragment) {
    try {
        Parse(text, "bad.pcd");
        ADD_FAILURE() << "no error; expected: " << fragment;
    } catch (const FormatError& error) {
        const std::string message = error.what();
        EXPECT_EQ(message.rfind("bad.pcd: ", 0), 0u) << message;
        EXPECT_NE(message.find(fragment), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

const std::vector<Spec> kXyz = {{"x", 'F', 4}, {"y", 'F', 4}, {"z", 'F', 4}};

TEST(PcdBadInput, MissingFileIsIoErrorNamingIt) {
    TempDir dir;
    try {
        LoadPcd(dir / "absent.pcd");
        FAIL();
    } catch (const IoError& error) {
        EXPECT_NE(std::string(error.what()).find("absent.pcd"), std::string::npos);
    }
    EXPECT_THROW(LoadPcd(dir.path()), IoError);  // a folder
}

TEST(PcdBadInput, TruncatedBinaryBlock) {
    std::string text = MakePcd(kXyz, {{1, 2, 3}, {4, 5, 6}}, "binary");
    text.resize(text.size() - 1);
    ExpectFormatError(text, "expected 24 bytes, file has 23");
}

TEST(PcdBadInput, HeaderThatDisagreesWithItself) {
    ExpectFormatError(MakePcd(kXyz, {{1, 2, 3}}, "binary", 2, 1), "POINTS 1 != WIDTH 2 x HEIGHT 1");
    ExpectFormatError("FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
                      "SIZE has 2 values for 3 FIELDS");
    ExpectFormatError("SIZE 4 4 4\nFIELDS x y z\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
                      "SIZE comes before FIELDS");
    ExpectFormatError("FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
                      "is not 1, 2, 4 or 8");
    ExpectFormatError("FIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
                      "TYPE F with SIZE 2");
    ExpectFormatError("FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nDATA ascii\n1 2 3\n",
                      "TYPE 'Q'");
    ExpectFormatError(
        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\nWIDTH 1\nDATA ascii\n1 2 3\n",
        "COUNT '0'");
    ExpectFormatError("FIELDS x y w\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
                      "lack x, y or z");
    ExpectFormatError("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -1\nDATA ascii\n", "WIDTH '-1'");
    ExpectFormatError("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nDATA ascii\n1 2 3\n",
                      "neither WIDTH nor POINTS");
    ExpectFormatError(
        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nVIEWPOINT 0 0 0 1 0 0\n"
        "DATA ascii\n1 2 3\n",
        "VIEWPOINT has 6 values");
    ExpectFormatError("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nCOLOUR red\nDATA ascii\n",
                      "unknown header line 'COLOUR'");
}

TEST(PcdBadInput, UnknownOrMissingData) {
    ExpectFormatError("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA binary_lz4\n",
                      "unknown DATA kind 'binary_lz4'");
    ExpectFormatError("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n", "no DATA line");
    ExpectFormatError("", "no DATA line");
    ExpectFormatError(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16),
                      "unknown header line '?PNG'");
}

TEST(PcdBadInput, AsciiDataThatDisagreesWithTheHeader) {
    const std::string head = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nDATA ascii\n";
    ExpectFormatError(head + "1 2 3\n", "header says 2");
    ExpectFormatError(head + "1 2 3\n4 5 6\n7 8 9\n", "more data lines than POINTS 2");
    ExpectFormatError(head + "1 2 3\n4 5\n", "line 2 has 2 values, FIELDS need 3");
    ExpectFormatError(head + "1 2 3\n4 5 6 7\n", "line 2 has 4 values");
    ExpectFormatError(head + "1 2 3\n4 five 6\n", "'five' is not a valid y value");
}

TEST(PcdBadInput, LzfSizesThatLie) {
    const std::string good = MakePcd(kXyz, {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}, "binary_compressed");
    const std::size_t sizes = good.find("binary_compressed\n") + 18;
    auto with_sizes = [&](std::uint32_t compressed, std::uint32_t uncompressed) {
        std::string text = good;
        std::memcpy(text.data() + sizes, &compressed, 4);
        std::memcpy(text.data() + sizes + 4, &uncompressed, 4);
        return text;
    };
    std::uint32_t compressed = 0;
    std::memcpy(&compressed, good.data() + sizes, 4);
    ASSERT_EQ(good.size(), sizes + 8 + compressed);
    ExpectFormatError(with_sizes(compressed + 1, 36), "but only");
    ExpectFormatError(with_sizes(compressed, 40), "uncompressed size 40 but the header");
    ExpectFormatError(good.substr(0, sizes + 5), "missing the two size words");
    // A corrupted stream: the back reference points before the start of the output.
    std::string corrupt = good;
    corrupt[sizes + 8] = static_cast<char>(0xe0);
    corrupt[sizes + 9] = static_cast<char>(0xff);
    ExpectFormatError(corrupt, "LZF data decompresses to");
    // Too few compressed bytes to expand to what the header claims.
    ExpectFormatError(with_sizes(compressed, 35), "uncompressed size 35");
}

TEST(PcdBadInput, AbsurdSizesAreRejectedBeforeAllocating) {
    // 4 billion points announced by a 100-byte file: every encoding must refuse, not allocate.
    const std::string head = "FIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nWIDTH 65535\nHEIGHT 65535\n";
    ExpectFormatError(head + "DATA binary\n1234", "expected");
    ExpectFormatError(head + "DATA ascii\n1 2 3\n", "bytes of data");
    std::string compressed = head + "DATA binary_compressed\n";
    const std::uint32_t sizes[2] = {4, 4294836225u % 0xffffffffu};
    compressed.append(reinterpret_cast<const char*>(sizes), 8);
    compressed += "abcd";
    ExpectFormatError(compressed, "uncompressed size");
    ExpectFormatError("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 99999999999\nDATA binary\n",
                      "larger than a PCD file can hold");
    ExpectFormatError(
        "FIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1048576 1048576 1048576\nWIDTH 9\n"
        "DATA binary\n",
        "larger than 16 MB");
    // A compressed block that claims a 50,000x expansion.
    std::string lying = MakePcd(kXyz, {}, "binary_compressed", 100000, 1);
    lying.replace(lying.find("POINTS 0"), 8, "POINTS 100000");
    const std::uint32_t claim[2] = {24, 1200000};
    lying.append(reinterpret_cast<const char*>(claim), 8);
    lying += std::string(24, '\0');
    lying.erase(lying.find("DATA binary_compressed\n") + 23, 8);  // the empty block's sizes
    ExpectFormatError(lying, "24 compressed bytes cannot hold 1200000");
}

TEST(PcdBadInput, SavingAnInconsistentCloudOrToAnUnwritablePath) {
    TempDir dir;
    PointCloud cloud = RandomCloud(1, 4, false, false, false);
    cloud.colours.resize(3);
    EXPECT_THROW(SavePcd(dir / "a.pcd", cloud), InvalidArgument);
    cloud.colours.clear();
    cloud.width = 2;
    cloud.height = 2;
    cloud.pixel = {0, 1, 1, 3};  // repeated
    EXPECT_THROW(SavePcd(dir / "a.pcd", cloud), InvalidArgument);
    cloud.pixel = {0, 1, 2, 4};  // outside the grid
    EXPECT_THROW(SavePcd(dir / "a.pcd", cloud), InvalidArgument);
    EXPECT_THROW(SavePcd(dir / "no" / "such" / "folder.pcd", PointCloud{}), IoError);
}

// --- The real fixtures -----------------------------------------------------------------------

TEST(PcdFixtures, MilkBinaryCompressed) {
    const auto path = OE3D_DATA_OR_SKIP("fixtures/objects/milk.pcd");
    const PointCloud cloud = LoadPcd(path);
    EXPECT_EQ(cloud.size(), 13704u);
    EXPECT_FALSE(cloud.has_colour());
    EXPECT_EQ(cloud.points[0], Eigen::Vector3f(-0.131607607f, -0.2095429f, 0.772000015f));
    const PointCloud colour = LoadPcd(OE3D_DATA_OR_SKIP("fixtures/objects/milk_color.pcd"));
    EXPECT_EQ(colour.points, cloud.points);
    ASSERT_EQ(colour.colours.size(), 13704u);
    EXPECT_EQ(colour.colours[0], (std::array<std::uint8_t, 3>{103, 90, 85}));
}

TEST(PcdFixtures, GoodObjectsBinary) {
    const std::pair<const char*, std::size_t> files[] = {
        {"good_bottle", 4054}, {"good_bowl", 4158}, {"good_plate", 4947}, {"good_vase", 5383}};
    for (const auto& [name, size] : files) {
        const PointCloud cloud =
            LoadPcd(OE3D_DATA_OR_SKIP(std::string("fixtures/objects/") + name + ".pcd"));
        EXPECT_EQ(cloud.size(), size) << name;
        EXPECT_EQ(cloud.colours.size(), size) << name;
    }
}

TEST(PcdFixtures, WashingtonAsciiWithImageCoordinates) {
    const PointCloud cloud = LoadPcd(OE3D_DATA_OR_SKIP("fixtures/objects/wrgbd_apple_1_1_1.pcd"));
    ASSERT_EQ(cloud.size(), 3161u);
    ASSERT_EQ(cloud.image_coords.size(), 3161u);
    EXPECT_EQ(cloud.image_coords[0], Eigen::Vector2i(314, 218));
    EXPECT_EQ(cloud.points[0], Eigen::Vector3f(-0.0077637597f, 0.73799998f, 0.028467119f));
    EXPECT_EQ(cloud.colours[0], (std::array<std::uint8_t, 3>{49, 30, 23}));
}

TEST(PcdFixtures, OrganizedScenes) {
    const PointCloud milk =
        LoadPcd(OE3D_DATA_OR_SKIP("fixtures/scenes/milk_cartoon_all_small_clorox.pcd"));
    EXPECT_EQ(milk.width, 640);
    EXPECT_EQ(milk.height, 480);
    EXPECT_EQ(milk.size(), 241407u);
    ASSERT_EQ(milk.pixel.size(), milk.size());
    for (std::size_t i = 1; i < milk.pixel.size(); ++i) ASSERT_LT(milk.pixel[i - 1], milk.pixel[i]);
    EXPECT_LT(milk.pixel.back(), 640 * 480);
    const PointCloud mug =
        LoadPcd(OE3D_DATA_OR_SKIP("fixtures/scenes/table_scene_mug_stereo_textured.pcd"));
    EXPECT_EQ(mug.size(), 209280u);
    // VIEWPOINT 0 0 0 0 1 0 0: stored, points not transformed.
    EXPECT_EQ(mug.sensor_orientation.coeffs(), Eigen::Vector4f(1, 0, 0, 0));
}

TEST(PcdFixtures, MosdLabels) {
    const PointCloud cloud = LoadPcd(OE3D_DATA_OR_SKIP("fixtures/scenes/mosd_test43.pcd"));
    ASSERT_EQ(cloud.size(), 170986u);
    ASSERT_EQ(cloud.labels.size(), cloud.size());
    std::set<std::uint32_t> objects;
    for (const auto label : cloud.labels) objects.insert(label / 10);
    EXPECT_GE(objects.size(), 8u);  // table + 7 labelled objects
}

TEST(PcdFixtures, SavedFixtureReadsBackIdentically) {
    const PointCloud cloud = LoadPcd(OE3D_DATA_OR_SKIP("fixtures/objects/milk_color.pcd"));
    TempDir dir;
    for (const auto encoding :
         {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
        SavePcd(dir / "copy.pcd", cloud, encoding);
        ExpectSameCloud(cloud, LoadPcd(dir / "copy.pcd"));
    }
}

}  // namespace
}  // namespace oe3d::io
