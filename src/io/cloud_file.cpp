#include "oe3d/io/cloud_file.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/io/pcd.h"
#include "oe3d/io/ply.h"
#include "oe3d/io/wrgbd_crop.h"

namespace oe3d::io {
namespace {

std::string LowerExtension(const std::filesystem::path& path) {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return extension;
}

[[noreturn]] void NotAView(const std::filesystem::path& path) {
    throw InvalidInput(path.string() +
                       ": not a point cloud file (expected .pcd, .ply or <view>_depthcrop.png)");
}

}  // namespace

bool IsCloudFile(const std::filesystem::path& path) {
    const std::string extension = LowerExtension(path);
    return extension == ".pcd" || extension == ".ply" || IsWrgbdDepthCrop(path);
}

PointCloud LoadCloud(const std::filesystem::path& path) {
    const std::string extension = LowerExtension(path);
    if (extension == ".pcd") return LoadPcd(path);
    if (extension == ".ply") return LoadPly(path);
    if (IsWrgbdDepthCrop(path)) return LoadWrgbdCrop(path);
    NotAView(path);
}

std::vector<std::filesystem::path> CloudInputs(const std::filesystem::path& path) {
    const std::string extension = LowerExtension(path);
    if (extension == ".pcd" || extension == ".ply") return {path};
    if (IsWrgbdDepthCrop(path)) return WrgbdCropInputs(path);
    NotAView(path);
}

}  // namespace oe3d::io
