// sensor_msgs/PointCloud2 to and from the node's plain cloud types (C++17, with ROS): shared by
// the node and its tools.
#pragma once

#include <sensor_msgs/PointCloud2.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "cloud_message.h"
#include "pipeline.h"

namespace oe3d::ros_node {

inline CloudLayout LayoutOf(const sensor_msgs::PointCloud2& cloud) {
    CloudLayout layout;
    layout.width = cloud.width;
    layout.height = cloud.height;
    layout.point_step = cloud.point_step;
    layout.row_step = cloud.row_step;
    layout.is_bigendian = cloud.is_bigendian != 0;
    for (const auto& field : cloud.fields) {
        layout.fields.push_back({field.name, field.offset, field.datatype, field.count});
    }
    return layout;
}

inline sensor_msgs::PointCloud2 ToMessage(const EncodedCloud& encoded) {
    sensor_msgs::PointCloud2 cloud;
    const CloudLayout& layout = encoded.layout;
    cloud.width = layout.width;
    cloud.height = layout.height;
    cloud.point_step = layout.point_step;
    cloud.row_step = layout.row_step;
    cloud.is_bigendian = layout.is_bigendian;
    cloud.is_dense = false;
    for (const auto& f : layout.fields) {
        sensor_msgs::PointField field;
        field.name = f.name;
        field.offset = f.offset;
        field.datatype = f.datatype;
        field.count = f.count;
        cloud.fields.push_back(field);
    }
    cloud.data = encoded.data;
    return cloud;
}

// An object's points as an unorganized x, y, z, rgb (float32) cloud.
inline sensor_msgs::PointCloud2 ToMessage(const ObjectCloud& object) {
    EncodedCloud encoded;
    const std::uint32_t points = static_cast<std::uint32_t>(object.xyz.size() / 3);
    encoded.layout.width = points;
    encoded.layout.height = 1;
    encoded.layout.point_step = 16;
    encoded.layout.row_step = 16 * points;
    const auto f32 = static_cast<std::uint8_t>(FieldType::kFloat32);
    encoded.layout.fields = {
        {"x", 0, f32, 1}, {"y", 4, f32, 1}, {"z", 8, f32, 1}, {"rgb", 12, f32, 1}};
    encoded.data.resize(std::size_t{16} * points);
    for (std::uint32_t i = 0; i < points; ++i) {
        std::uint8_t* p = encoded.data.data() + std::size_t{16} * i;
        std::memcpy(p, &object.xyz[std::size_t{3} * i], 12);
        const std::uint32_t packed = 0xff000000u | (std::uint32_t{object.rgb[3 * i]} << 16) |
                                     (std::uint32_t{object.rgb[3 * i + 1]} << 8) |
                                     std::uint32_t{object.rgb[3 * i + 2]};
        std::memcpy(p + 12, &packed, 4);
    }
    sensor_msgs::PointCloud2 cloud = ToMessage(encoded);
    cloud.is_dense = true;
    return cloud;
}

}  // namespace oe3d::ros_node
