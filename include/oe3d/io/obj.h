// Wavefront OBJ meshes with their MTL materials (paulbourke.net/dataformats/obj/ and /mtl/).
//
// Reading: `v` (x y z, an optional w or vertex colour ignored), `vt`, `f` (v, v/vt, v//vn,
// v/vt/vn; negative indices count back from the last vertex; polygons triangulated as fans),
// `mtllib` and `usemtl`. Of a material, `Kd` gives the diffuse colour and `map_Kd` a texture
// (PNG or JPEG); everything else (`vn`, groups, smoothing, lines, points, other material
// statements) is skipped. A face before any `usemtl`, or whose material has no Kd, has the
// default grey. Paths in `mtllib` and `map_Kd` are relative to the OBJ's folder (or, with
// ParseObj, whatever the ResourceReader resolves them to).
//
// Errors (one line naming the file, and the line for syntax errors): IoError for a missing
// OBJ; FormatError for a malformed number or face, an index out of range, a non-finite vertex,
// a `usemtl` naming a material no library defines, a missing or unreadable MTL or texture;
// InvalidInput for a mesh without faces. Limits: at most 2^26 vertices and faces, textures of
// at most 8192 x 8192.
//
// Threading: free functions without shared state.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "oe3d/io/mesh.h"

namespace oe3d::io {

// Returns the bytes of the file `relative` names (a path as written in the OBJ or MTL, relative
// to the OBJ's folder); throws IoError when there is none. Lets a mesh be read from an archive.
using ResourceReader = std::function<std::vector<std::uint8_t>(const std::string& relative)>;

// Reads an OBJ file, its MTL libraries and textures from the file's folder.
TriangleMesh LoadObj(const std::filesystem::path& path);

// Parses an OBJ held in memory; `name` names it in messages; `resources` gives its MTL
// libraries and textures (a reader that always throws reads an OBJ with no materials).
TriangleMesh ParseObj(std::span<const std::uint8_t> bytes, const std::string& name,
                      const ResourceReader& resources);

}  // namespace oe3d::io
