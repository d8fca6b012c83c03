#include "settings.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "oe3d/core/error.h"
#include "segmentation_settings.h"

namespace oe3d::ros_node {
namespace {

using scene::SegmentationParams;

// One parameter and, for the segmentation's, how it sets SegmentationParams.
struct Row {
    ParamSpec spec;
    std::function<void(const ParamValue&, SegmentationParams&)> apply;
};

float AsFloat(const ParamValue& v) { return static_cast<float>(std::get<double>(v)); }

const std::vector<Row>& Rows() {
    static const std::vector<Row> rows = [] {
        const SegmentationParams d;
        const auto& c = d.convex;
        using T = ParamType;
        std::vector<Row> r;
        const auto add = [&r](std::string name, std::string cli, T type, ParamValue value,
                              std::string help,
                              std::function<void(const ParamValue&, SegmentationParams&)> apply =
                                  nullptr) {
            r.push_back({{std::move(name), std::move(cli), type, std::move(value), std::move(help)},
                         std::move(apply)});
        };
        // The node's own.
        add("memory", "MEMORY", T::kString, std::string(),
            "The memory file (required): made by `oe3d init` or `oe3d scene teach --create`, "
            "shared with every other oe3d process");
        add("cloud_topic", "", T::kString, std::string("/camera/depth_registered/points"),
            "The organized XYZ + RGB sensor_msgs/PointCloud2 to segment (a Kinect-class driver's)");
        add("objects_topic", "", T::kString, std::string("~objects"),
            "Where the objects (oe3d_ros/Objects) of each cloud are published");
        add("markers_topic", "", T::kString, std::string("~markers"),
            "Where the objects' boxes and labels (visualization_msgs/MarkerArray) are published");
        add("history", "", T::kInt, 8,
            "Segmented clouds kept for teaching, correcting and object clouds by stamp");
        add("unknown_threshold", "--unknown-threshold", T::kDouble, 0.0,
            "Answer unknown when the distance over the category's spread exceeds this (0 = the "
            "memory's own setting)");
        add("threads", "--threads", T::kInt, 2,
            "Threads over a cloud's objects (features and recognition; 0 = every core), as "
            "`oe3d serve`");
        add("timeout", "--timeout", T::kDouble, 5.0,
            "Seconds a change waits for the memory's write lock, as `oe3d serve`");
        // The segmentation, as `oe3d scene recognize`.
        add("up", "--up", T::kString, std::string(),
            "Up axis 'x,y,z' in the cloud's frame (default: the camera's vertical)");
        add("max_plane_angle", "--max-plane-angle", T::kDouble, double{d.max_plane_angle_deg},
            "Largest angle between the table's normal and the up axis, degrees",
            [](const ParamValue& v, SegmentationParams& p) { p.max_plane_angle_deg = AsFloat(v); });
        add("plane_distance", "--plane-distance", T::kDouble, double{d.plane_distance},
            "Table inlier band, metres",
            [](const ParamValue& v, SegmentationParams& p) { p.plane_distance = AsFloat(v); });
        add("min_height", "--min-height", T::kDouble, double{d.min_height},
            "Object points start this high, metres",
            [](const ParamValue& v, SegmentationParams& p) { p.min_height = AsFloat(v); });
        add("max_height", "--max-height", T::kDouble, double{d.max_height},
            "Object points end this high, metres",
            [](const ParamValue& v, SegmentationParams& p) { p.max_height = AsFloat(v); });
        add("segmenter", "--segmenter", T::kString, scene::SegmenterName(d.segmenter),
            "euclidean or convex (supervoxels + LCCP)",
            [](const ParamValue& v, SegmentationParams& p) {
                p.segmenter = scene::ParseSegmenter(std::get<std::string>(v));
            });
        add("cluster_tolerance", "--cluster-tolerance", T::kDouble, double{d.cluster_tolerance},
            "Clustering distance, metres (euclidean)",
            [](const ParamValue& v, SegmentationParams& p) { p.cluster_tolerance = AsFloat(v); });
        add("voxel_resolution", "--voxel-resolution", T::kDouble, double{c.voxel_resolution},
            "Voxel size, metres (convex)", [](const ParamValue& v, SegmentationParams& p) {
                p.convex.voxel_resolution = AsFloat(v);
            });
        add("seed_resolution", "--seed-resolution", T::kDouble, double{c.seed_resolution},
            "Supervoxel seed spacing, metres (convex)",
            [](const ParamValue& v, SegmentationParams& p) {
                p.convex.seed_resolution = AsFloat(v);
            });
        add("normal_importance", "--normal-importance", T::kDouble, double{c.normal_importance},
            "Supervoxel weight of normals (convex)",
            [](const ParamValue& v, SegmentationParams& p) {
                p.convex.normal_importance = AsFloat(v);
            });
        add("colour_importance", "--colour-importance", T::kDouble, double{c.colour_importance},
            "Supervoxel weight of colour (convex)", [](const ParamValue& v, SegmentationParams& p) {
                p.convex.colour_importance = AsFloat(v);
            });
        add("concavity_tolerance", "--concavity-tolerance", T::kDouble,
            double{c.concavity_tolerance_deg},
            "Concave edges flatter than this join, degrees (convex)",
            [](const ParamValue& v, SegmentationParams& p) {
                p.convex.concavity_tolerance_deg = AsFloat(v);
            });
        add("sanity_criterion", "--sanity-criterion", T::kBool, c.sanity_criterion,
            "Cut edges whose convexity is singular (convex)",
            [](const ParamValue& v, SegmentationParams& p) {
                p.convex.sanity_criterion = std::get<bool>(v);
            });
        add("step_criterion", "--step-criterion", T::kBool, c.step_criterion,
            "Cut parallel patches offset along their normals (convex)",
            [](const ParamValue& v, SegmentationParams& p) {
                p.convex.step_criterion = std::get<bool>(v);
            });
        add("step_tolerance", "--step-tolerance", T::kDouble, double{c.step_tolerance},
            "Slack of the step criterion, voxels (convex)",
            [](const ParamValue& v, SegmentationParams& p) {
                p.convex.step_tolerance = AsFloat(v);
            });
        add("colour_threshold", "--colour-threshold", T::kDouble, double{c.colour_threshold},
            "Cut flat edges whose mean colours differ more than this, 0 = off (convex)",
            [](const ParamValue& v, SegmentationParams& p) {
                p.convex.colour_threshold = AsFloat(v);
            });
        add("min_segment_points", "--min-segment-points", T::kInt, c.min_segment_points,
            "Smaller segments merge into their best neighbour, points (convex)",
            [](const ParamValue& v, SegmentationParams& p) {
                p.convex.min_segment_points = std::get<int>(v);
            });
        add("min_cluster_size", "--min-cluster-size", T::kInt, d.min_cluster_size,
            "Smallest object, points", [](const ParamValue& v, SegmentationParams& p) {
                p.min_cluster_size = std::get<int>(v);
            });
        add("max_cluster_size", "--max-cluster-size", T::kInt, d.max_cluster_size,
            "Largest object, points", [](const ParamValue& v, SegmentationParams& p) {
                p.max_cluster_size = std::get<int>(v);
            });
        add("seed", "--seed", T::kInt, static_cast<int>(d.seed), "Seed of the table's RANSAC",
            [](const ParamValue& v, SegmentationParams& p) {
                p.seed = static_cast<std::uint64_t>(std::get<int>(v));
            });
        return r;
    }();
    return rows;
}

const Row& FindRow(const std::string& name) {
    for (const Row& row : Rows()) {
        if (row.spec.name == name) return row;
    }
    throw InvalidArgument("parameter ~" + name + ": unknown (oe3d_ros has no such parameter)");
}

ParamType TypeOf(const ParamValue& value) {
    switch (value.index()) {
        case 0:
            return ParamType::kBool;
        case 1:
            return ParamType::kInt;
        case 2:
            return ParamType::kDouble;
        default:
            return ParamType::kString;
    }
}

Eigen::Vector3f ParseUp(const std::string& text) {
    std::vector<float> values;
    std::stringstream stream(text);
    std::string item;
    const std::string problem = "parameter ~up '" + text + "': expected three numbers x,y,z";
    while (std::getline(stream, item, ',')) {
        try {
            std::size_t used = 0;
            values.push_back(std::stof(item, &used));
            if (used != item.size()) throw InvalidArgument(problem);
        } catch (const std::exception&) {
            throw InvalidArgument(problem);
        }
    }
    if (values.size() != 3) throw InvalidArgument(problem);
    const Eigen::Vector3f up(values[0], values[1], values[2]);
    if (!up.allFinite() || up.norm() == 0.0f) {
        throw InvalidArgument("parameter ~up '" + text + "': must be a finite non-zero vector");
    }
    return up;
}

}  // namespace

const std::vector<ParamSpec>& ParamSpecs() {
    static const std::vector<ParamSpec> specs = [] {
        std::vector<ParamSpec> s;
        for (const Row& row : Rows()) s.push_back(row.spec);
        return s;
    }();
    return specs;
}

std::string ParamTypeName(ParamType type) {
    switch (type) {
        case ParamType::kBool:
            return "bool";
        case ParamType::kInt:
            return "int";
        case ParamType::kDouble:
            return "double";
        case ParamType::kString:
            return "string";
    }
    return "string";
}

std::string ParamText(const ParamValue& value) {
    switch (TypeOf(value)) {
        case ParamType::kBool:
            return std::get<bool>(value) ? "true" : "false";
        case ParamType::kInt:
            return std::to_string(std::get<int>(value));
        case ParamType::kDouble: {
            char text[32];
            // Shortest of %g's precisions that reads back as the same float (the library's
            // parameters are floats: 0.0075, not 0.0074999998).
            for (int precision = 1; precision <= 17; ++precision) {
                std::snprintf(text, sizeof text, "%.*g", precision, std::get<double>(value));
                if (static_cast<float>(std::stod(text)) ==
                    static_cast<float>(std::get<double>(value))) {
                    break;
                }
            }
            return text;
        }
        case ParamType::kString:
            return std::get<std::string>(value);
    }
    return "";
}

Settings::Settings() {
    for (const Row& row : Rows()) values_[row.spec.name] = row.spec.default_value;
}

void Settings::Set(const std::string& name, const ParamValue& value) {
    const ParamSpec& spec = FindRow(name).spec;
    const ParamType given = TypeOf(value);
    if (spec.type == ParamType::kDouble && given == ParamType::kInt) {
        values_[name] = static_cast<double>(std::get<int>(value));
        return;
    }
    if (given != spec.type) {
        throw InvalidArgument("parameter ~" + name + ": expected a " + ParamTypeName(spec.type) +
                              ", got the " + ParamTypeName(given) + " " + ParamText(value));
    }
    values_[name] = value;
}

const ParamValue& Settings::Get(const std::string& name, ParamType type) const {
    const ParamSpec& spec = FindRow(name).spec;
    if (spec.type != type) {
        throw InvalidArgument("parameter ~" + name + " is a " + ParamTypeName(spec.type) +
                              ", not a " + ParamTypeName(type));
    }
    return values_.at(name);
}

bool Settings::Bool(const std::string& name) const {
    return std::get<bool>(Get(name, ParamType::kBool));
}
int Settings::Int(const std::string& name) const {
    return std::get<int>(Get(name, ParamType::kInt));
}
double Settings::Double(const std::string& name) const {
    return std::get<double>(Get(name, ParamType::kDouble));
}
const std::string& Settings::String(const std::string& name) const {
    return std::get<std::string>(Get(name, ParamType::kString));
}

void Settings::Validate() const {
    if (String("memory").empty()) {
        throw InvalidArgument(
            "parameter ~memory is required: the memory file (`oe3d init` or `oe3d scene teach "
            "--create` makes one)");
    }
    for (const char* topic : {"cloud_topic", "objects_topic", "markers_topic"}) {
        if (String(topic).empty()) {
            throw InvalidArgument("parameter ~" + std::string(topic) + " must not be empty");
        }
    }
    const int history = Int("history");
    if (history < 1 || history > 1000) {
        throw InvalidArgument("parameter ~history must be in 1..1000, got " +
                              std::to_string(history));
    }
    const double threshold = Double("unknown_threshold");
    if (!std::isfinite(threshold) || threshold < 0.0) {
        throw InvalidArgument("parameter ~unknown_threshold must be 0 or more, got " +
                              ParamText(threshold));
    }
    const int threads = Int("threads");
    if (threads < 0 || threads > 1024) {
        throw InvalidArgument("parameter ~threads must be in 0..1024, got " +
                              std::to_string(threads));
    }
    const double timeout = Double("timeout");
    if (!(timeout >= 0.0 && timeout <= 3600.0)) {
        throw InvalidArgument("parameter ~timeout must be in 0..3600 seconds, got " +
                              ParamText(timeout));
    }
    if (Int("seed") < 0) {
        throw InvalidArgument("parameter ~seed must be 0 or more, got " +
                              std::to_string(Int("seed")));
    }
    SegmentationOf(*this);
}

scene::SegmentationParams SegmentationOf(const Settings& settings) {
    scene::SegmentationParams params;
    for (const Row& row : Rows()) {
        if (!row.apply) continue;
        ParamValue value;
        switch (row.spec.type) {
            case ParamType::kBool:
                value = settings.Bool(row.spec.name);
                break;
            case ParamType::kInt:
                value = settings.Int(row.spec.name);
                break;
            case ParamType::kDouble:
                value = settings.Double(row.spec.name);
                break;
            case ParamType::kString:
                value = settings.String(row.spec.name);
                break;
        }
        try {
            row.apply(value, params);
        } catch (const InvalidArgument& error) {
            throw InvalidArgument("parameter ~" + row.spec.name + ": " + error.what());
        }
    }
    if (!settings.String("up").empty()) params.up = ParseUp(settings.String("up"));
    try {
        params.Validate();
    } catch (const InvalidArgument& error) {
        throw InvalidArgument(std::string("parameters: ") + error.what());
    }
    return params;
}

}  // namespace oe3d::ros_node
