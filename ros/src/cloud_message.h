// A sensor_msgs/PointCloud2 without ROS types: its layout (fields, steps, byte order) and bytes,
// what the node checks a cloud against, and clouds made from files for bags and benchmarks.
//
// The clouds the node reads are those of Kinect-class drivers (openni, freenect, realsense):
// organized (height > 1: one point per pixel, NaN where the sensor saw nothing), little-endian,
// float32 x, y, z, and the colour packed in a 4-byte rgb or rgba field (float32 or uint32,
// 0x00RRGGBB: red in bits 16-23), at any offsets within point_step.
//
// This header is C++17 and includes nothing of the library (the node's ROS side includes it).
//
// Threading: plain values and pure functions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace oe3d::ros_node {

// sensor_msgs/PointField's datatype codes.
enum class FieldType : std::uint8_t {
    kInt8 = 1,
    kUint8 = 2,
    kInt16 = 3,
    kUint16 = 4,
    kInt32 = 5,
    kUint32 = 6,
    kFloat32 = 7,
    kFloat64 = 8,
};

struct CloudField {
    std::string name;
    std::uint32_t offset = 0;
    std::uint8_t datatype = 0;  // FieldType
    std::uint32_t count = 1;
};

struct CloudLayout {
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::uint32_t point_step = 0;  // bytes per point
    std::uint32_t row_step = 0;    // bytes per row
    bool is_bigendian = false;
    std::vector<CloudField> fields;
};

// Why a cloud cannot be segmented (kNone: it can).
enum class CloudProblem {
    kNone,
    kEmpty,           // no points at all
    kEncoding,        // big-endian, or the data's size disagrees with the steps
    kFieldLayout,     // x, y, z (or rgb) missing, of another type, or beyond point_step
    kUnorganized,     // height 1: no image grid (pixels, masks, image boxes)
    kNoColour,        // no rgb or rgba field
    kNoFinitePoints,  // every point NaN or infinite
    kNoTable,         // segmented, but no table plane was found (not a bad cloud: a view)
};

// "empty", "encoding", "field layout", "unorganized", "no colour", "no finite points",
// "no table"; "" for kNone.
std::string ProblemName(CloudProblem problem);

struct EncodedCloud {
    CloudLayout layout;
    std::vector<std::uint8_t> data;  // row_step * height bytes
};

// An organized cloud file (PCD or PLY) as a Kinect driver publishes it: point_step 32 with x,
// y, z at 0, 4, 8 and rgb (float32) at 16 (PCL's PointXYZRGB), NaN at the pixels without a
// point. Throws the library's errors (IoError, FormatError; InvalidInput when the file is not
// organized).
EncodedCloud EncodeCloudFile(const std::filesystem::path& path);

// Clouds that the node must reject with `problem` (each but kNone and kNoTable), made from
// `good` (an organized cloud of EncodeCloudFile): for the tests and the documentation.
EncodedCloud MakeBadCloud(const EncodedCloud& good, CloudProblem problem);

}  // namespace oe3d::ros_node
