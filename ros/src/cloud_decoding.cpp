#include "cloud_decoding.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "oe3d/io/cloud_file.h"

namespace oe3d::ros_node {
namespace {

std::string TypeName(std::uint8_t datatype) {
    switch (static_cast<FieldType>(datatype)) {
        case FieldType::kInt8:
            return "INT8";
        case FieldType::kUint8:
            return "UINT8";
        case FieldType::kInt16:
            return "INT16";
        case FieldType::kUint16:
            return "UINT16";
        case FieldType::kInt32:
            return "INT32";
        case FieldType::kUint32:
            return "UINT32";
        case FieldType::kFloat32:
            return "FLOAT32";
        case FieldType::kFloat64:
            return "FLOAT64";
    }
    return "type " + std::to_string(datatype);
}

const CloudField* Find(const CloudLayout& layout, const std::string& name) {
    for (const CloudField& field : layout.fields) {
        if (field.name == name) return &field;
    }
    return nullptr;
}

// The offset of a 4-byte field of one of `types`, checked against point_step.
std::uint32_t FourByteField(const CloudLayout& layout, const CloudField& field,
                            std::initializer_list<FieldType> types, const char* expected) {
    bool type_ok = false;
    for (FieldType type : types) type_ok |= field.datatype == static_cast<std::uint8_t>(type);
    if (!type_ok || field.count != 1) {
        throw BadCloud(CloudProblem::kFieldLayout,
                       "field " + field.name + " is " + std::to_string(field.count) + " x " +
                           TypeName(field.datatype) + ", expected one " + expected);
    }
    if (std::uint64_t{field.offset} + 4 > layout.point_step) {
        throw BadCloud(CloudProblem::kFieldLayout,
                       "field " + field.name + " at offset " + std::to_string(field.offset) +
                           " lies beyond point_step " + std::to_string(layout.point_step));
    }
    return field.offset;
}

template <typename T>
T Load(const std::uint8_t* at) {
    T value;
    std::memcpy(&value, at, sizeof value);
    return value;
}

constexpr std::uint32_t kPointStep = 32;  // PCL's PointXYZRGB, as Kinect drivers publish
constexpr std::uint32_t kRgbOffset = 16;

}  // namespace

std::string ProblemName(CloudProblem problem) {
    switch (problem) {
        case CloudProblem::kNone:
            return "";
        case CloudProblem::kEmpty:
            return "empty";
        case CloudProblem::kEncoding:
            return "encoding";
        case CloudProblem::kFieldLayout:
            return "field layout";
        case CloudProblem::kUnorganized:
            return "unorganized";
        case CloudProblem::kNoColour:
            return "no colour";
        case CloudProblem::kNoFinitePoints:
            return "no finite points";
        case CloudProblem::kNoTable:
            return "no table";
    }
    return "";
}

io::PointCloud DecodeCloud(const CloudLayout& layout, const std::uint8_t* data, std::size_t size) {
    const std::uint64_t points = std::uint64_t{layout.width} * layout.height;
    if (points == 0) {
        throw BadCloud(CloudProblem::kEmpty, "empty cloud (" + std::to_string(layout.width) +
                                                 " x " + std::to_string(layout.height) +
                                                 " points)");
    }
    if (layout.is_bigendian) {
        throw BadCloud(CloudProblem::kEncoding,
                       "big-endian data (is_bigendian true): only little-endian clouds are read");
    }
    if (layout.point_step == 0 ||
        std::uint64_t{layout.row_step} < std::uint64_t{layout.width} * layout.point_step) {
        throw BadCloud(CloudProblem::kEncoding,
                       "row_step " + std::to_string(layout.row_step) + " is less than width " +
                           std::to_string(layout.width) + " x point_step " +
                           std::to_string(layout.point_step));
    }
    const std::uint64_t expected = std::uint64_t{layout.row_step} * layout.height;
    if (size != expected) {
        throw BadCloud(CloudProblem::kEncoding, "data has " + std::to_string(size) +
                                                    " bytes, row_step x height is " +
                                                    std::to_string(expected));
    }
    std::uint32_t offset[3];
    const char* names[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
        const CloudField* field = Find(layout, names[a]);
        if (!field) {
            throw BadCloud(CloudProblem::kFieldLayout,
                           std::string("no field ") + names[a] + " (x, y, z must be FLOAT32)");
        }
        offset[a] = FourByteField(layout, *field, {FieldType::kFloat32}, "FLOAT32");
    }
    if (layout.height == 1) {
        throw BadCloud(CloudProblem::kUnorganized,
                       "unorganized cloud (height 1, " + std::to_string(layout.width) +
                           " points): an organized RGB-D cloud (one point per pixel) is needed");
    }
    const CloudField* colour = Find(layout, "rgb");
    if (!colour) colour = Find(layout, "rgba");
    if (!colour) {
        throw BadCloud(
            CloudProblem::kNoColour,
            "no rgb or rgba field: an XYZ + RGB cloud is needed (fields: " +
                [&] {
                    std::string list;
                    for (const auto& f : layout.fields) {
                        list += (list.empty() ? "" : " ") + f.name;
                    }
                    return list.empty() ? std::string("none") : list;
                }() +
                ")");
    }
    const std::uint32_t rgb =
        FourByteField(layout, *colour, {FieldType::kFloat32, FieldType::kUint32},
                      "FLOAT32 or UINT32 (packed 0x00RRGGBB)");

    io::PointCloud cloud;
    cloud.width = static_cast<int>(layout.width);
    cloud.height = static_cast<int>(layout.height);
    cloud.points.reserve(static_cast<std::size_t>(points));
    cloud.colours.reserve(static_cast<std::size_t>(points));
    cloud.pixel.reserve(static_cast<std::size_t>(points));
    for (std::uint32_t row = 0; row < layout.height; ++row) {
        const std::uint8_t* line = data + std::uint64_t{row} * layout.row_step;
        for (std::uint32_t col = 0; col < layout.width; ++col) {
            const std::uint8_t* p = line + std::uint64_t{col} * layout.point_step;
            const Eigen::Vector3f xyz(Load<float>(p + offset[0]), Load<float>(p + offset[1]),
                                      Load<float>(p + offset[2]));
            if (!xyz.allFinite()) continue;
            const auto packed = Load<std::uint32_t>(p + rgb);
            cloud.points.push_back(xyz);
            cloud.colours.push_back({static_cast<std::uint8_t>((packed >> 16) & 0xff),
                                     static_cast<std::uint8_t>((packed >> 8) & 0xff),
                                     static_cast<std::uint8_t>(packed & 0xff)});
            cloud.pixel.push_back(
                static_cast<std::int32_t>(std::uint64_t{row} * layout.width + col));
        }
    }
    if (cloud.points.empty()) {
        throw BadCloud(CloudProblem::kNoFinitePoints, "no finite point among the " +
                                                          std::to_string(points) +
                                                          " (every x, y, z NaN or infinite)");
    }
    return cloud;
}

EncodedCloud EncodeCloud(const io::PointCloud& cloud) {
    if (!cloud.organized() || cloud.pixel.size() != cloud.size()) {
        throw InvalidInput("cloud is not organized (height " + std::to_string(cloud.height) + ")");
    }
    if (!cloud.has_colour()) throw InvalidInput("cloud has no colours");
    EncodedCloud encoded;
    CloudLayout& layout = encoded.layout;
    layout.width = static_cast<std::uint32_t>(cloud.width);
    layout.height = static_cast<std::uint32_t>(cloud.height);
    layout.point_step = kPointStep;
    layout.row_step = kPointStep * layout.width;
    const auto f32 = static_cast<std::uint8_t>(FieldType::kFloat32);
    layout.fields = {
        {"x", 0, f32, 1}, {"y", 4, f32, 1}, {"z", 8, f32, 1}, {"rgb", kRgbOffset, f32, 1}};
    const std::size_t pixels = std::size_t{layout.width} * layout.height;
    encoded.data.assign(pixels * kPointStep, 0);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < pixels; ++i) {
        std::uint8_t* p = encoded.data.data() + i * kPointStep;
        for (int a = 0; a < 3; ++a) std::memcpy(p + 4 * a, &nan, 4);
    }
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const auto pixel = static_cast<std::size_t>(cloud.pixel[i]);
        if (pixel >= pixels) throw InvalidInput("cloud: pixel index beyond its image");
        std::uint8_t* p = encoded.data.data() + pixel * kPointStep;
        std::memcpy(p, cloud.points[i].data(), 12);
        const auto& c = cloud.colours[i];
        // Alpha 255 as PCL's PointXYZRGB; the reader ignores it.
        const std::uint32_t packed = 0xff000000u | (std::uint32_t{c[0]} << 16) |
                                     (std::uint32_t{c[1]} << 8) | std::uint32_t{c[2]};
        std::memcpy(p + kRgbOffset, &packed, 4);
    }
    return encoded;
}

EncodedCloud EncodeCloudFile(const std::filesystem::path& path) {
    try {
        return EncodeCloud(io::LoadCloud(path));
    } catch (const InvalidInput& error) {
        throw InvalidInput(path.string() + ": " + error.what());
    }
}

EncodedCloud MakeBadCloud(const EncodedCloud& good, CloudProblem problem) {
    EncodedCloud bad = good;
    const std::uint32_t step = good.layout.point_step;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    switch (problem) {
        case CloudProblem::kEmpty:
            bad.layout.width = 0;
            bad.layout.height = 0;
            bad.layout.row_step = 0;
            bad.data.clear();
            break;
        case CloudProblem::kEncoding:
            // A driver that sends one row short of what the header says.
            bad.data.resize(bad.data.size() - bad.layout.row_step);
            break;
        case CloudProblem::kFieldLayout:
            // x, y, z declared as float64 (a generic converter's output).
            for (auto& field : bad.layout.fields) {
                if (field.name == "x" || field.name == "y" || field.name == "z") {
                    field.datatype = static_cast<std::uint8_t>(FieldType::kFloat64);
                }
            }
            break;
        case CloudProblem::kUnorganized: {
            // The finite points in one row, as a filtered cloud.
            std::vector<std::uint8_t> kept;
            for (std::size_t i = 0; i + step <= good.data.size(); i += step) {
                if (std::isfinite(Load<float>(good.data.data() + i))) {
                    kept.insert(kept.end(), good.data.begin() + static_cast<std::ptrdiff_t>(i),
                                good.data.begin() + static_cast<std::ptrdiff_t>(i + step));
                }
            }
            bad.data = std::move(kept);
            bad.layout.height = 1;
            bad.layout.width = static_cast<std::uint32_t>(bad.data.size() / step);
            bad.layout.row_step = bad.layout.width * step;
            break;
        }
        case CloudProblem::kNoColour:
            std::erase_if(bad.layout.fields,
                          [](const CloudField& f) { return f.name == "rgb" || f.name == "rgba"; });
            break;
        case CloudProblem::kNoFinitePoints:
            for (std::size_t i = 0; i + step <= bad.data.size(); i += step) {
                for (int a = 0; a < 3; ++a) std::memcpy(bad.data.data() + i + 4 * a, &nan, 4);
            }
            break;
        case CloudProblem::kNone:
        case CloudProblem::kNoTable:
            throw InvalidArgument("MakeBadCloud: '" + ProblemName(problem) +
                                  "' is not a bad cloud");
    }
    return bad;
}

}  // namespace oe3d::ros_node
