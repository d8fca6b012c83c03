// Tests of the mesh type (texture sampling, surface colour, bounds) and of LoadMesh's choice of
// reader by extension.
#include "oe3d/io/mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "oe3d/core/error.h"
#include "png_writer.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

using Rgb = std::array<std::uint8_t, 3>;

// 3 x 2 texels: the top row 0 1 2, the bottom row 3 4 5 (red = 10 * index).
Texture Numbered() {
    Texture texture;
    texture.name = "numbered";
    texture.width = 3;
    texture.height = 2;
    for (int i = 0; i < 6; ++i) {
        texture.rgb.insert(texture.rgb.end(), {static_cast<std::uint8_t>(10 * i), 0, 7});
    }
    return texture;
}

int Index(const Texture& texture, float u, float v) { return texture.At(u, v)[0] / 10; }

TEST(Texture, NearestTexelWithVFromTheBottom) {
    const Texture texture = Numbered();
    EXPECT_EQ(Index(texture, 0.1f, 0.1f), 3);  // bottom left
    EXPECT_EQ(Index(texture, 0.5f, 0.1f), 4);
    EXPECT_EQ(Index(texture, 0.9f, 0.1f), 5);
    EXPECT_EQ(Index(texture, 0.1f, 0.9f), 0);  // top left
    EXPECT_EQ(Index(texture, 0.9f, 0.9f), 2);
    EXPECT_EQ(texture.At(0.5f, 0.5f), (Rgb{10, 0, 7}));  // v = 0.5 starts the top row
}

TEST(Texture, CoordinatesWrap) {
    const Texture texture = Numbered();
    EXPECT_EQ(Index(texture, 1.1f, 0.1f), 3);
    EXPECT_EQ(Index(texture, -0.1f, 0.1f), 5);
    EXPECT_EQ(Index(texture, 0.1f, -0.1f), 0);
    EXPECT_EQ(Index(texture, 3.9f, 7.6f), 2);
    EXPECT_EQ(Index(texture, 1.0f, 1.0f), 3);  // 1 wraps to 0
    EXPECT_EQ(Index(texture, -1e-9f, 0.1f), 5);
    EXPECT_EQ(Index(texture, NAN, INFINITY), 3);  // treated as 0
}

TEST(Texture, EmptyOrInconsistentIsGrey) {
    Texture texture;
    EXPECT_EQ(texture.At(0.5f, 0.5f), (Rgb{128, 128, 128}));
    texture = Numbered();
    texture.rgb.pop_back();
    EXPECT_EQ(texture.At(0.5f, 0.5f), (Rgb{128, 128, 128}));
}

TriangleMesh TwoTriangles() {
    TriangleMesh mesh;
    mesh.vertices = {{0, 0, 0}, {3, 0, -1}, {0, 2, 5}, {-1, 1, 1}};
    mesh.faces = {{0, 1, 2}, {0, 2, 3}};
    return mesh;
}

TEST(TriangleMesh, ColourAtTexturedUntexturedAndUncoloured) {
    TriangleMesh mesh = TwoTriangles();
    EXPECT_FALSE(mesh.has_colour());
    EXPECT_EQ(mesh.ColourAt(1, 0.2f, 0.2f), (Rgb{128, 128, 128}));
    mesh.face_colours = {{1, 2, 3}, {4, 5, 6}};
    EXPECT_TRUE(mesh.has_colour());
    EXPECT_EQ(mesh.ColourAt(1, 0.2f, 0.2f), (Rgb{4, 5, 6}));
    mesh.textures = {Numbered()};
    mesh.face_textures = {0, -1};
    // Face 0's corners at texture coordinates (0, 0), (1, 0), (0, 1).
    mesh.face_uvs = {{Eigen::Vector2f(0, 0), Eigen::Vector2f(1, 0), Eigen::Vector2f(0, 1)},
                     {Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0)}};
    EXPECT_EQ(mesh.ColourAt(0, 0.0f, 0.0f)[0] / 10, 3);   // the first corner: (0, 0)
    EXPECT_EQ(mesh.ColourAt(0, 0.95f, 0.0f)[0] / 10, 5);  // near the second: (0.95, 0)
    EXPECT_EQ(mesh.ColourAt(0, 0.0f, 0.95f)[0] / 10, 0);  // near the third: (0, 0.95)
    EXPECT_EQ(mesh.ColourAt(0, 0.4f, 0.55f)[0] / 10, 1);  // (0.4, 0.55)
    EXPECT_EQ(mesh.ColourAt(1, 0.2f, 0.2f), (Rgb{4, 5, 6}));
    EXPECT_THROW(mesh.ColourAt(2, 0.2f, 0.2f), InvalidArgument);
}

TEST(TriangleMesh, Bounds) {
    const TriangleMesh empty;
    EXPECT_EQ(empty.Bounds()[0], Eigen::Vector3f::Zero());
    EXPECT_EQ(empty.Bounds()[1], Eigen::Vector3f::Zero());
    EXPECT_TRUE(empty.empty());
    const auto bounds = TwoTriangles().Bounds();
    EXPECT_EQ(bounds[0], Eigen::Vector3f(-1, 0, -1));
    EXPECT_EQ(bounds[1], Eigen::Vector3f(3, 2, 5));
}

TEST(LoadMesh, ByExtension) {
    EXPECT_TRUE(IsMeshFile("a/chair.obj"));
    EXPECT_TRUE(IsMeshFile("CHAIR.OBJ"));
    EXPECT_TRUE(IsMeshFile("chair.Ply"));
    EXPECT_FALSE(IsMeshFile("chair.pcd"));
    EXPECT_FALSE(IsMeshFile("chair.mtl"));
    EXPECT_FALSE(IsMeshFile("obj"));

    testing::TempDir dir;
    const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    testing::WriteBytes(dir / "tri.OBJ",
                        {reinterpret_cast<const std::uint8_t*>(obj.data()), obj.size()});
    EXPECT_EQ(LoadMesh(dir / "tri.OBJ").faces.size(), 1u);
    const std::string ply =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    testing::WriteBytes(dir / "tri.ply",
                        {reinterpret_cast<const std::uint8_t*>(ply.data()), ply.size()});
    EXPECT_EQ(LoadMesh(dir / "tri.ply").faces.size(), 1u);
    testing::WriteBytes(dir / "tri.stl",
                        {reinterpret_cast<const std::uint8_t*>(obj.data()), obj.size()});
    try {
        LoadMesh(dir / "tri.stl");
        ADD_FAILURE() << "no error";
    } catch (const InvalidInput& error) {
        EXPECT_EQ(std::string(error.what()),
                  (dir / "tri.stl").string() + ": not a mesh file (expected .obj or .ply)");
    }
    const std::string points = "v 0 0 0\nv 1 0 0\n";
    testing::WriteBytes(dir / "points.obj",
                        {reinterpret_cast<const std::uint8_t*>(points.data()), points.size()});
    EXPECT_THROW(LoadMesh(dir / "points.obj"), InvalidInput);
    EXPECT_THROW(LoadMesh(dir / "missing.obj"), IoError);
}

}  // namespace
}  // namespace oe3d::io
