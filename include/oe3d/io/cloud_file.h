// Reading one object view whatever its format: a point cloud file chosen by its extension, or a
// Washington RGB-D cropped view given by its _depthcrop.png.
#pragma once

#include <filesystem>
#include <vector>

#include "oe3d/io/point_cloud.h"

namespace oe3d::io {

// True for the files LoadCloud reads: .pcd and .ply (case-insensitive), and names ending in
// _depthcrop.png (case-insensitive; wrgbd_crop.h).
bool IsCloudFile(const std::filesystem::path& path);

// LoadPcd for .pcd, LoadPly for .ply, LoadWrgbdCrop with default WrgbdCropParams for a
// _depthcrop.png; anything else is InvalidInput.
PointCloud LoadCloud(const std::filesystem::path& path);

// Every file LoadCloud(path) reads, in a fixed order: the file itself for .pcd and .ply; the
// depth crop, colour crop, _loc.txt and (when present) the mask for a crop view. What a cache of
// a view's features must hash. InvalidInput as LoadCloud for other names.
std::vector<std::filesystem::path> CloudInputs(const std::filesystem::path& path);

}  // namespace oe3d::io
