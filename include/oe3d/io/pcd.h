// Point Cloud Data (PCD) v0.7 files, the format of PCL (pointclouds.org/documentation/
// tutorials/pcd_file_format.html).
//
// Reading: DATA ascii, binary and binary_compressed (LZF, field-major layout); organized and
// unorganized clouds; FIELDS in any order and of any TYPE/SIZE (I/U 1,2,4,8 bytes, F 4,8 bytes)
// and COUNT. x y z are required; rgb/rgba (packed float or uint32), normal_x/y/z, label and
// imX imY are kept; every other field is skipped. VIEWPOINT is stored in sensor_origin and
// sensor_orientation and the points are left untransformed (as pcl::io::loadPCDFile does).
// Points with a non-finite x, y or z are dropped; organized clouds record each kept point's
// grid index in `pixel`. A cloud with only NaN points loads as an empty cloud.
//
// Errors: a missing or unreadable file is an IoError; a header or data block that is not what
// the format says (truncated data, POINTS != WIDTH*HEIGHT, lying LZF sizes, absurd sizes) is a
// FormatError. Messages are one line naming the file. Sizes are checked against the bytes
// actually present before anything is allocated.
//
// Threading: these are free functions without shared state; call them from any thread.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "oe3d/io/point_cloud.h"

namespace oe3d::io {

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

// Reads a PCD file.
PointCloud LoadPcd(const std::filesystem::path& path);

// Parses a PCD file held in memory; `name` names it in error messages (used by the fuzzers).
PointCloud ParsePcd(std::span<const std::uint8_t> bytes, const std::string& name);

// Writes x y z, plus rgb (packed float, as PCL writes it) when the cloud has colours, plus
// normal_x normal_y normal_z when it has normals, plus label (U 4) when it has labels, plus imX
// imY (F 4, as the Washington RGB-D files) when it has image coordinates, and the VIEWPOINT
// from sensor_origin and sensor_orientation. An organized cloud with one `pixel` per point is
// written as its full WIDTH x HEIGHT grid, the cells without a point as NaN points, so that it
// reads back organized with the same pixels; any other cloud is written unorganized
// (WIDTH = size, HEIGHT = 1). Every encoding reads back exactly (ascii floats are written in
// their shortest exact form). Throws InvalidArgument for an inconsistent cloud (an attribute
// array of another length, a pixel outside the grid or repeated), IoError when the file
// cannot be written.
void SavePcd(const std::filesystem::path& path, const PointCloud& cloud,
             PcdEncoding encoding = PcdEncoding::kBinary);

}  // namespace oe3d::io
