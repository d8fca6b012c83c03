// Polygon File Format (PLY, Turk 1994; paulbourke.net/dataformats/ply/) point clouds and
// triangle meshes.
//
// Point clouds (LoadPly, ParsePly):
// Reading: format ascii 1.0, binary_little_endian 1.0 and binary_big_endian 1.0. Of the
// `vertex` element, x y z are required; red green blue (and alpha, ignored) become colours
// (uchar kept as is, float/double in [0, 1] scaled to 0..255), nx ny nz become normals. Every
// other property (including list properties) and every other element (faces, edges, ...) is
// skipped, whatever its position in the file. Vertices with a non-finite coordinate are
// dropped. The cloud is unorganized (height 1, width = number of vertices in the file).
//
// Meshes (LoadPlyMesh, ParsePlyMesh): the same header and vertex reading, and the `face`
// element's `vertex_indices` (or `vertex_index`) list, of any integer count and index type;
// polygons are triangulated as fans around their first corner, and triangles with a repeated
// corner (so every face of fewer than three corners) are dropped. A face's colour is its own
// red green blue when the face element has them, else the mean of its corners' vertex colours,
// else none (mesh.h). Elements other than vertex and face are skipped.
//
// Errors: IoError for a missing file; FormatError (one line naming the file) for a bad header,
// truncated data, counts larger than the file could hold, or malformed ascii values; for a mesh
// also a non-finite vertex, a face index out of range or negative, or more than
// 2^26 vertices or triangles. A file without a face element, with zero faces or with only
// degenerate ones is InvalidInput for LoadPlyMesh and ParsePlyMesh.
//
// Threading: free functions without shared state.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "oe3d/io/mesh.h"
#include "oe3d/io/point_cloud.h"

namespace oe3d::io {

// Reads a PLY file.
PointCloud LoadPly(const std::filesystem::path& path);

// Parses a PLY file held in memory; `name` names it in error messages (used by the fuzzers).
PointCloud ParsePly(std::span<const std::uint8_t> bytes, const std::string& name);

// Reads a PLY mesh.
TriangleMesh LoadPlyMesh(const std::filesystem::path& path);

// Parses a PLY mesh held in memory; `name` names it in error messages.
TriangleMesh ParsePlyMesh(std::span<const std::uint8_t> bytes, const std::string& name);

}  // namespace oe3d::io
