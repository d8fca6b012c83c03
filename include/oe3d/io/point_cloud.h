// A point cloud as read from a sensor file (PCD or PLY).
//
// Data contract: `points` holds only finite points (NaN/inf points are dropped on load); every
// optional per-point array is either empty or exactly points.size() long, in the same order.
// For an organized cloud (height > 1), pixel[i] is the row-major index (row * width + col) of
// point i in the sensor's image grid, so later stages can map points back to pixels.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace oe3d::io {

struct PointCloud {
    std::vector<Eigen::Vector3f> points;               // finite points only
    std::vector<Eigen::Vector3f> normals;              // empty, or from the file's normal_* fields
    std::vector<std::array<std::uint8_t, 3>> colours;  // empty, or RGB per point
    std::vector<std::uint32_t> labels;                 // empty, or the file's `label` field
    std::vector<Eigen::Vector2i> image_coords;         // empty, or the file's imX imY fields
    std::vector<std::int32_t> pixel;                   // organized clouds: grid index per point

    // The file's WIDTH and HEIGHT (an unorganized cloud has height 1).
    int width = 0;
    int height = 1;
    // The file's VIEWPOINT: sensor origin and orientation (identity when absent).
    Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();
    Eigen::Quaternionf sensor_orientation = Eigen::Quaternionf::Identity();

    std::size_t size() const { return points.size(); }
    bool empty() const { return points.empty(); }
    bool organized() const { return height > 1; }
    bool has_colour() const { return !colours.empty(); }
    bool has_normals() const { return !normals.empty(); }
    bool has_labels() const { return !labels.empty(); }
};

}  // namespace oe3d::io
