// Tests of the PLY reader: the three formats, every property type, skipped properties, list
// properties and other elements before and after the vertices, and bad input; then meshes:
// faces of every count and index type, before or after the vertices, colours, and bad input.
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

// ---- Meshes (LoadPlyMesh, ParsePlyMesh)

TriangleMesh ParseMesh(const std::string& bytes) {
    return ParsePlyMesh({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()},
                        "t.ply");
}

using Rgb = std::array<std::uint8_t, 3>;

struct MeshLayout {
    std::string format = "ascii";
    std::string count_type = "uchar";
    std::string index_type = "int";
    std::string list_name = "vertex_indices";
    bool faces_first = false;
};

// Five coloured vertices; faces: a quad, a triangle, one of two corners and one with a repeated
// corner (both dropped); an edge element between or after.
std::string MeshPly(const MeshLayout& layout) {
    const bool ascii = layout.format == "ascii";
    const bool big = layout.format == "binary_big_endian";
    const std::string vertex_header =
        "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    const std::string face_header = "element face 4\nproperty uchar flags\nproperty list " +
                                    layout.count_type + " " + layout.index_type + " " +
                                    layout.list_name + "\n";
    const std::string edge_header = "element edge 1\nproperty int vertex1\nproperty int vertex2\n";
    std::string out = "ply\nformat " + layout.format + " 1.0\n";
    out += layout.faces_first ? face_header + edge_header + vertex_header
                              : vertex_header + edge_header + face_header;
    out += "end_header\n";
    const float xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0.5f, -1}};
    const int rgb[5][3] = {{0, 0, 0}, {30, 60, 90}, {60, 120, 180}, {90, 2, 2}, {255, 255, 255}};
    const std::vector<std::vector<int>> faces = {{0, 1, 2, 3}, {1, 4, 2}, {0, 1}, {2, 2, 3}};
    std::string vertices, edges, face_data;
    for (int v = 0; v < 5; ++v) {
        if (ascii) {
            vertices += std::to_string(xyz[v][0]) + " " + std::to_string(xyz[v][1]) + " " +
                        std::to_string(xyz[v][2]) + " " + std::to_string(rgb[v][0]) + " " +
                        std::to_string(rgb[v][1]) + " " + std::to_string(rgb[v][2]) + "\n";
            continue;
        }
        for (const float c : xyz[v]) Put<float>(vertices, c, big);
        for (const int c : rgb[v]) Put<std::uint8_t>(vertices, static_cast<std::uint8_t>(c), big);
    }
    if (ascii) {
        edges = "0 1\n";
    } else {
        Put<std::int32_t>(edges, 0, big);
        Put<std::int32_t>(edges, 1, big);
    }
    for (const auto& face : faces) {
        if (ascii) {
            face_data += "9 " + std::to_string(face.size());
            for (const int i : face) face_data += " " + std::to_string(i);
            face_data += "\n";
            continue;
        }
        Put<std::uint8_t>(face_data, 9, big);
        const auto n = face.size();
        if (layout.count_type == "uchar") {
            Put<std::uint8_t>(face_data, static_cast<std::uint8_t>(n), big);
        } else {
            Put<std::int32_t>(face_data, static_cast<std::int32_t>(n), big);
        }
        for (const int i : face) {
            if (layout.index_type == "int") {
                Put<std::int32_t>(face_data, i, big);
            } else {
                Put<std::uint32_t>(face_data, static_cast<std::uint32_t>(i), big);
            }
        }
    }
    out += layout.faces_first ? face_data + edges + vertices : vertices + edges + face_data;
    return out;
}

void ExpectMesh(const TriangleMesh& mesh, const std::string& what) {
    ASSERT_EQ(mesh.vertices.size(), 5u) << what;
    EXPECT_EQ(mesh.vertices[4], Eigen::Vector3f(2, 0.5f, -1)) << what;
    ASSERT_EQ(mesh.faces.size(), 3u) << what;
    EXPECT_EQ(mesh.faces[0], (std::array<std::uint32_t, 3>{0, 1, 2})) << what;
    EXPECT_EQ(mesh.faces[1], (std::array<std::uint32_t, 3>{0, 2, 3})) << what;
    EXPECT_EQ(mesh.faces[2], (std::array<std::uint32_t, 3>{1, 4, 2})) << what;
    // The rounded mean of each triangle's corner colours.
    ASSERT_EQ(mesh.face_colours.size(), 3u) << what;
    EXPECT_EQ(mesh.face_colours[0], (Rgb{30, 60, 90})) << what;
    EXPECT_EQ(mesh.face_colours[1], (Rgb{50, 41, 61})) << what;  // 40.67, 60.67 rounded
    EXPECT_EQ(mesh.face_colours[2], (Rgb{115, 145, 175})) << what;
    EXPECT_TRUE(mesh.textures.empty()) << what;
    EXPECT_TRUE(mesh.face_uvs.empty()) << what;
}

TEST(PlyMesh, EveryFormatCountAndIndexTypeAndOrder) {
    for (const std::string format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
        for (const std::string count : {"uchar", "int"}) {
            for (const std::string index : {"int", "uint"}) {
                for (const bool faces_first : {false, true}) {
                    const MeshLayout layout{format, count, index,
                                            faces_first ? "vertex_index" : "vertex_indices",
                                            faces_first};
                    ExpectMesh(ParseMesh(MeshPly(layout)), format + " " + count + " " + index +
                                                               (faces_first ? " faces first" : ""));
                }
            }
        }
    }
}

TEST(PlyMesh, FacesOwnColoursWinAndCloudsStillRead) {
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
        "element face 1\nproperty list uchar uint vertex_indices\nproperty float red\n"
        "property float green\nproperty float blue\nend_header\n"
        "0 0 0 1 2 3\n1 0 0 4 5 6\n0 1 0 7 8 9\n";
    const TriangleMesh mesh = ParseMesh(head + "3 0 1 2 1.0 0.5 0\n");
    ASSERT_EQ(mesh.face_colours.size(), 1u);
    EXPECT_EQ(mesh.face_colours[0], (Rgb{255, 128, 0}));
    // Without colours anywhere, none.
    const TriangleMesh plain = ParseMesh(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 2 1 0\n");
    EXPECT_EQ(plain.faces[0], (std::array<std::uint32_t, 3>{2, 1, 0}));
    EXPECT_TRUE(plain.face_colours.empty());
    // The point cloud reader ignores the faces of a mesh file.
    EXPECT_EQ(Parse(MeshPly({})).size(), 5u);
}

TEST(PlyMesh, LoadsFromFile) {
    testing::TempDir dir;
    const std::string text = MeshPly({"binary_big_endian", "int", "int", "vertex_indices", true});
    std::ofstream(dir / "mesh.ply", std::ios::binary)
        .write(text.data(), static_cast<std::streamsize>(text.size()));
    ExpectMesh(LoadPlyMesh(dir / "mesh.ply"), "file");
    EXPECT_THROW(LoadPlyMesh(dir / "missing.ply"), IoError);
}

void ExpectMeshError(const std::string& text, const std::string& fragment) {
    try {
        ParseMesh(text);
        ADD_FAILURE() << "no error; expected: " << fragment;
    } catch (const FormatError& error) {
        const std::string message = error.what();
        EXPECT_EQ(message.rfind("t.ply: ", 0), 0u) << message;
        EXPECT_NE(message.find(fragment), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

TEST(PlyMeshBadInput, NoFacesIsInvalidInput) {
    const std::string vertices =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\n";
    for (const std::string& text :
         {vertices + "end_header\n0 0 0\n1 0 0\n0 1 0\n",
          vertices + "element face 0\nproperty list uchar int vertex_indices\nend_header\n"
                     "0 0 0\n1 0 0\n0 1 0\n",
          vertices + "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
                     "0 0 0\n1 0 0\n0 1 0\n2 0 1\n3 1 1 2\n"}) {
        try {
            ParseMesh(text);
            ADD_FAILURE() << "no error for " << text;
        } catch (const InvalidInput& error) {
            EXPECT_EQ(std::string(error.what()).rfind("t.ply: the mesh has no faces", 0), 0u)
                << error.what();
        }
        EXPECT_EQ(Parse(text).size(), 3u);  // still a point cloud
    }
}

TEST(PlyMeshBadInput, Truncated) {
    for (const std::string format : {"binary_little_endian", "binary_big_endian"}) {
        const std::string full = MeshPly({format, "int", "int", "vertex_indices", false});
        ExpectMeshError(full.substr(0, full.size() - 3), "data ends inside element 'face'");
        const std::size_t data = full.find("end_header\n") + 11;
        ExpectMeshError(full.substr(0, data + 20), "data ends inside element 'vertex'");
        const std::string first = MeshPly({format, "uchar", "uint", "vertex_indices", true});
        ExpectMeshError(first.substr(0, first.find("end_header\n") + 11 + 9),
                        "data ends inside element 'face'");
        // A corner count that points past the end.
        std::string lying = full;
        lying[lying.size() - 4 * 3 - 4] = 0x7f;
        ExpectMeshError(lying, "data ends inside element 'face'");
    }
}

TEST(PlyMeshBadInput, BadFacesAndVertices) {
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n";
    ExpectMeshError(head + "3 0 1 3\n", "face vertex index 3 is out of range (3 vertices)");
    ExpectMeshError(head + "3 0 -1 2\n", "face 0 has a negative or too large vertex index");
    ExpectMeshError(head + "3 0 4294967296 2\n", "face 0 has a negative or too large");
    ExpectMeshError(head + "3 0 x 2\n", "'x' in element 'face' is not a number");
    ExpectMeshError(head + "3 0 1\n", "data ends inside element 'face'");
    ExpectMeshError(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n",
        "vertex 1 is not finite");
    ExpectMeshError(MixedPly("binary_little_endian"), "vertex 1 is not finite");
    ExpectMeshError(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int corners\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "element face has no vertex_indices list");
    ExpectMeshError(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar float vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "face property vertex_indices holds non-integers");
    ExpectMeshError(
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 18446744073709551615\n"
        "property list uchar int vertex_indices\nend_header\n",
        "more than 67108864 faces");
    ExpectMeshError(
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1000\n"
        "property list uchar int vertex_indices\nend_header\n" +
            std::string(36, '\0') + "123",
        "element face count 1000 is more than the data could hold");
}

}  // namespace
}  // namespace oe3d::io
