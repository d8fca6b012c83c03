#include "oe3d/io/mesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/io/obj.h"
#include "oe3d/io/ply.h"

namespace oe3d::io {
namespace {

std::string LowerExtension(const std::filesystem::path& path) {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return extension;
}

// The texel index of coordinate t (wrapped to [0, 1)) along an axis of n texels.
int Texel(float t, int n) {
    if (!std::isfinite(t)) t = 0.0f;
    float wrapped = t - std::floor(t);  // in [0, 1], 1 only by rounding of a tiny negative t
    const int i = static_cast<int>(wrapped * static_cast<float>(n));
    return std::clamp(i, 0, n - 1);
}

}  // namespace

std::array<std::uint8_t, 3> Texture::At(float u, float v) const {
    if (width <= 0 || height <= 0 ||
        rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3) {
        return {128, 128, 128};
    }
    const int x = Texel(u, width);
    const int y = height - 1 - Texel(v, height);  // v = 0 is the bottom row
    const std::size_t at = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(x)) *
                           3;
    return {rgb[at], rgb[at + 1], rgb[at + 2]};
}

std::array<std::uint8_t, 3> TriangleMesh::ColourAt(std::size_t face, float b1, float b2) const {
    if (face >= faces.size()) {
        throw InvalidArgument("TriangleMesh::ColourAt: face " + std::to_string(face) +
                              " of a mesh of " + std::to_string(faces.size()) + " faces");
    }
    if (face < face_textures.size() && face < face_uvs.size()) {
        const std::int32_t texture = face_textures[face];
        if (texture >= 0 && static_cast<std::size_t>(texture) < textures.size()) {
            const auto& uv = face_uvs[face];
            const Eigen::Vector2f at = (1.0f - b1 - b2) * uv[0] + b1 * uv[1] + b2 * uv[2];
            return textures[static_cast<std::size_t>(texture)].At(at.x(), at.y());
        }
    }
    if (face < face_colours.size()) return face_colours[face];
    return {128, 128, 128};
}

std::array<Eigen::Vector3f, 2> TriangleMesh::Bounds() const {
    if (vertices.empty()) return {Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()};
    Eigen::Vector3f low = vertices.front(), high = vertices.front();
    for (const Eigen::Vector3f& p : vertices) {
        low = low.cwiseMin(p);
        high = high.cwiseMax(p);
    }
    return {low, high};
}

bool IsMeshFile(const std::filesystem::path& path) {
    const std::string extension = LowerExtension(path);
    return extension == ".obj" || extension == ".ply";
}

TriangleMesh LoadMesh(const std::filesystem::path& path) {
    const std::string extension = LowerExtension(path);
    TriangleMesh mesh;
    if (extension == ".obj") {
        mesh = LoadObj(path);
    } else if (extension == ".ply") {
        mesh = LoadPlyMesh(path);
    } else {
        throw InvalidInput(path.string() + ": not a mesh file (expected .obj or .ply)");
    }
    // Both readers refuse a mesh without faces; kept here so that LoadMesh's promise does not
    // depend on them.
    if (mesh.empty()) throw InvalidInput(path.string() + ": the mesh has no faces");
    return mesh;
}

}  // namespace oe3d::io
