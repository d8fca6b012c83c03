// A picture of what RViz shows of the node's markers over a scene, drawn headless with cairo:
// the organized scene as its camera saw it (each point's colour at its pixel), and the markers'
// line segments and texts projected into that image with the camera's intrinsics, which are
// fitted to the cloud itself (col = fx x / z + cx, row = fy y / z + cy by least squares over its
// points: exact for a cloud a depth camera made).
//
// This header is C++17 (the drawing tool's ROS side includes it).
//
// Threading: a pure function of its arguments, writing only `png`.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace oe3d::ros_node {

struct DrawnSegment {
    std::array<double, 3> a{};  // in the cloud's frame, metres
    std::array<double, 3> b{};
    std::array<double, 3> colour{};  // rgb in [0, 1]
};

struct DrawnText {
    std::array<double, 3> position{};  // the text's centre, in the cloud's frame
    std::string text;
    std::array<double, 3> colour{};
};

// Draws `scene` (an organized cloud file) with the segments and texts. Throws the library's
// errors (IoError, FormatError; InvalidInput for an unorganized scene or one whose intrinsics
// cannot be fitted).
void DrawMarkers(const std::filesystem::path& scene, const std::vector<DrawnSegment>& segments,
                 const std::vector<DrawnText>& texts, const std::filesystem::path& png);

}  // namespace oe3d::ros_node
