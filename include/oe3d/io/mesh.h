// A triangle mesh as read from a model file (Wavefront OBJ with its MTL, or PLY), the input of
// the virtual depth camera (camera/depth_camera.h).
//
// Data contract: every vertex is finite; every face holds three indices < vertices.size()
// (polygons are triangulated as fans when read); face_colours is empty or faces.size() long
// (the face's diffuse colour, sRGB 0..255); face_uvs and face_textures are both empty or both
// faces.size() long: face f samples textures[face_textures[f]] at its corners' texture
// coordinates, or has no texture when face_textures[f] is -1. A textured face's colour is the
// texture's, an untextured face's face_colours[f] (or none when face_colours is empty).
// Units are the file's own (Sweet Home 3D models are in centimetres): callers scale.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace oe3d::io {

// An RGB image, row-major from the top row, 3 bytes a pixel.
struct Texture {
    std::string name;  // the file it came from, for messages
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;  // width * height * 3

    // The colour at texture coordinates (u, v): OBJ's convention (v = 0 at the bottom row),
    // wrapped (repeat) and sampled at the nearest texel.
    std::array<std::uint8_t, 3> At(float u, float v) const;
};

struct TriangleMesh {
    std::vector<Eigen::Vector3f> vertices;
    std::vector<std::array<std::uint32_t, 3>> faces;
    std::vector<std::array<std::uint8_t, 3>> face_colours;  // empty, or one per face
    std::vector<std::array<Eigen::Vector2f, 3>> face_uvs;   // empty, or one per face
    std::vector<std::int32_t> face_textures;                // empty, or one per face (-1: none)
    std::vector<Texture> textures;

    bool empty() const { return faces.empty(); }
    bool has_colour() const { return !face_colours.empty() || !textures.empty(); }

    // The surface colour of face f at barycentric coordinates (b1, b2) of its second and third
    // corners (the first has 1 - b1 - b2); grey (128) when the mesh has no colour.
    std::array<std::uint8_t, 3> ColourAt(std::size_t face, float b1, float b2) const;

    // Axis-aligned bounds of the vertices (min, max); both zero for an empty mesh.
    std::array<Eigen::Vector3f, 2> Bounds() const;
};

// True for the files LoadMesh reads: .obj and .ply (case-insensitive).
bool IsMeshFile(const std::filesystem::path& path);

// LoadObj for .obj, LoadPlyMesh for .ply; anything else is InvalidInput. A mesh with no faces
// is an InvalidInput naming the file.
TriangleMesh LoadMesh(const std::filesystem::path& path);

}  // namespace oe3d::io
