// The TriangleMesh data contract (io/mesh.h), checked by the mesh fuzz targets: a violation
// traps, so that libFuzzer reports it as a crash.
#pragma once

#include <cstddef>

#include "oe3d/io/mesh.h"

namespace oe3d::fuzz {

inline void CheckMeshContract(const io::TriangleMesh& mesh) {
    if (mesh.faces.empty()) __builtin_trap();  // the readers refuse a mesh without faces
    for (const auto& vertex : mesh.vertices) {
        if (!vertex.allFinite()) __builtin_trap();
    }
    for (const auto& face : mesh.faces) {
        for (const auto index : face) {
            if (index >= mesh.vertices.size()) __builtin_trap();
        }
    }
    const std::size_t faces = mesh.faces.size();
    if (!mesh.face_colours.empty() && mesh.face_colours.size() != faces) __builtin_trap();
    if (mesh.face_uvs.size() != mesh.face_textures.size()) __builtin_trap();
    if (!mesh.face_uvs.empty() && mesh.face_uvs.size() != faces) __builtin_trap();
    for (const auto texture : mesh.face_textures) {
        if (texture < -1 || texture >= static_cast<long>(mesh.textures.size())) __builtin_trap();
    }
    for (const auto& texture : mesh.textures) {
        if (texture.width < 1 || texture.height < 1 || texture.width > 8192 ||
            texture.height > 8192 ||
            texture.rgb.size() != static_cast<std::size_t>(texture.width) *
                                      static_cast<std::size_t>(texture.height) * 3) {
            __builtin_trap();
        }
    }
    // Sample every face once, at its centre and at a corner.
    for (std::size_t f = 0; f < faces; ++f) {
        (void)mesh.ColourAt(f, 1.0f / 3.0f, 1.0f / 3.0f);
        (void)mesh.ColourAt(f, 1.0f, 0.0f);
    }
    (void)mesh.Bounds();
}

}  // namespace oe3d::fuzz
