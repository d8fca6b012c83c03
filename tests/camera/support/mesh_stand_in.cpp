// A private stand-in for the mesh functions of io/mesh.h that the camera's tests and benchmark
// call (TriangleMesh::ColourAt and Bounds, Texture::At), written to the header's contract. The
// build compiles it only while src/io/mesh.cpp, which defines them, does not exist.
#include <algorithm>
#include <cmath>

#include "oe3d/io/mesh.h"

namespace oe3d::io {

std::array<std::uint8_t, 3> Texture::At(float u, float v) const {
    if (width <= 0 || height <= 0) return {128, 128, 128};
    const float wrapped_u = u - std::floor(u);
    const float wrapped_v = v - std::floor(v);
    const int col = std::min(static_cast<int>(wrapped_u * static_cast<float>(width)), width - 1);
    // v = 0 is the bottom row; rgb starts at the top row.
    const int from_bottom =
        std::min(static_cast<int>(wrapped_v * static_cast<float>(height)), height - 1);
    const int row = height - 1 - from_bottom;
    const std::size_t at =
        (static_cast<std::size_t>(row) * static_cast<std::size_t>(width) + col) * 3;
    return {rgb[at], rgb[at + 1], rgb[at + 2]};
}

std::array<std::uint8_t, 3> TriangleMesh::ColourAt(std::size_t face, float b1, float b2) const {
    if (!face_textures.empty() && face_textures[face] >= 0) {
        const auto& uv = face_uvs[face];
        const Eigen::Vector2f at = (1.0f - b1 - b2) * uv[0] + b1 * uv[1] + b2 * uv[2];
        return textures[static_cast<std::size_t>(face_textures[face])].At(at.x(), at.y());
    }
    if (!face_colours.empty()) return face_colours[face];
    return {128, 128, 128};
}

std::array<Eigen::Vector3f, 2> TriangleMesh::Bounds() const {
    if (vertices.empty()) return {Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()};
    Eigen::Vector3f low = vertices[0];
    Eigen::Vector3f high = vertices[0];
    for (const auto& v : vertices) {
        low = low.cwiseMin(v);
        high = high.cwiseMax(v);
    }
    return {low, high};
}

}  // namespace oe3d::io
