// Reading a point cloud file whatever its format, chosen by the file's extension.
#pragma once

#include <filesystem>

#include "oe3d/io/point_cloud.h"

namespace oe3d::io {

// True for the extensions LoadCloud reads: .pcd and .ply, case-insensitive.
bool IsCloudFile(const std::filesystem::path& path);

// LoadPcd for .pcd, LoadPly for .ply (case-insensitive); any other extension is InvalidInput.
PointCloud LoadCloud(const std::filesystem::path& path);

}  // namespace oe3d::io
