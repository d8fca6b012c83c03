// Wavefront OBJ meshes with their MTL materials (paulbourke.net/dataformats/obj/ and /mtl/).
//
// Reading: `v` (x y z, an optional w or vertex colour ignored), `vt` (u [v], v = 0 when absent),
// `f` (and the old `fo`; corners v, v/vt, v//vn, v/vt/vn; negative indices count back from the
// last one defined, positive ones may name a vertex defined further on; polygons triangulated as
// fans around their first corner; triangles with a repeated corner, so faces of one or two
// corners, are dropped), `mtllib` (several, several a line; each file read once) and `usemtl`
// (a material may be defined by an `mtllib` after it). Of a material (`newmtl`), `Kd` gives the
// diffuse colour (`Kd r` is grey; `Kd spectral` and `Kd xyz` keep the default) and `map_Kd` a
// texture (PNG or JPEG, told by its signature; options such as -s, -o, -bm are skipped, the rest
// of the line is the file name); everything else (`vn`, groups, smoothing, lines, points,
// curves, other material statements) is skipped. A face before any `usemtl`, or whose material
// has no Kd, has the default grey (128). A texture is read only when a face with texture
// coordinates on every corner shows it; other faces of a textured material take its Kd. Paths
// in `mtllib` and `map_Kd` are relative to the OBJ's folder (or, with ParseObj, whatever the
// ResourceReader resolves them to), with backslashes read as '/'. Lines: LF or CRLF, a
// backslash at the end continues a line, a token starting with '#' starts a comment.
//
// Errors (one line naming the file, and the line for syntax errors: "<obj>:<line>: ..." or
// "<obj>: <mtl>:<line>: ..."): IoError for a missing OBJ; FormatError for a malformed number
// or face corner, an index out of range, a non-finite vertex or texture coordinate, a `usemtl`
// naming a material no library defines, a missing or unreadable MTL or texture (naming it);
// InvalidInput for a mesh without faces. Limits: at most 2^26 vertices, texture coordinates and
// triangles, textures of at most 8192 x 8192 pixels (a JPEG of at most 500 scans).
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
// to the OBJ's folder, backslashes made '/'); throws IoError when there is none (any
// oe3d::Error it throws becomes the reader's FormatError naming the file). Lets a mesh be read
// from an archive.
using ResourceReader = std::function<std::vector<std::uint8_t>(const std::string& relative)>;

// Reads an OBJ file, its MTL libraries and textures from the file's folder.
TriangleMesh LoadObj(const std::filesystem::path& path);

// Parses an OBJ held in memory; `name` names it in messages; `resources` gives its MTL
// libraries and textures (a reader that always throws reads an OBJ with no materials).
TriangleMesh ParseObj(std::span<const std::uint8_t> bytes, const std::string& name,
                      const ResourceReader& resources);

}  // namespace oe3d::io
