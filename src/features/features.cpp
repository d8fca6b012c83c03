#include "oe3d/features/features.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/text.h"
#include "oe3d/features/colour.h"
#include "oe3d/features/esf.h"
#include "oe3d/features/normals.h"
#include "oe3d/features/point_index.h"
#include "oe3d/features/spin_image.h"

namespace oe3d::features {
namespace {

constexpr float kMaxLength = 10.0f;  // metres: no object view or scene is larger
constexpr int kMaxImageWidth = 64;
constexpr int kMaxThreads = 1024;

std::string Number(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", value);
    return text;
}

void CheckLength(const char* name, float value) {
    if (!(value > 0.0f && value <= kMaxLength)) {
        throw InvalidArgument(std::string("feature parameter ") + name + " = " + Number(value) +
                              ": must be in (0, 10] metres");
    }
}

}  // namespace

void FeatureParams::Validate() const {
    CheckLength("voxel_size", voxel_size);
    CheckLength("normal_radius", normal_radius);
    CheckLength("support_length", support_length);
    if (image_width < 1 || image_width > kMaxImageWidth) {
        throw InvalidArgument("feature parameter image_width = " + std::to_string(image_width) +
                              ": must be in 1..64");
    }
    if (!(support_angle_cos >= 0.0f && support_angle_cos <= 1.0f)) {
        throw InvalidArgument("feature parameter support_angle_cos = " + Number(support_angle_cos) +
                              ": must be in [0, 1]");
    }
    if (keypoint_mode != KeypointMode::kNearestToCentroid &&
        keypoint_mode != KeypointMode::kNearestToCentre) {
        throw InvalidArgument("feature parameter keypoint_mode: unknown value");
    }
    if (min_points < 1) {
        throw InvalidArgument("feature parameter min_points = " + std::to_string(min_points) +
                              ": must be at least 1");
    }
    if (threads < 0 || threads > kMaxThreads) {
        throw InvalidArgument("feature parameter threads = " + std::to_string(threads) +
                              ": must be in 0..1024 (0 = every core)");
    }
    try {
        EsfParams{esf_samples, 64, esf_seed}.Validate();
    } catch (const InvalidArgument&) {
        throw InvalidArgument("feature parameter esf_samples = " + std::to_string(esf_samples) +
                              ": must be in 1..1000000");
    }
    colour.Validate();
}

std::string FeatureParams::Key() const {
    return "vs=" + Number(voxel_size) +
           ";kp=" + (keypoint_mode == KeypointMode::kNearestToCentre ? "centre" : "centroid") +
           ";nr=" + Number(normal_radius) + ";iw=" + std::to_string(image_width) +
           ";sl=" + Number(support_length) + ";sac=" + Number(support_angle_cos) +
           ";min=" + std::to_string(min_points) +
           (esf ? ";esf=" + std::to_string(esf_samples) + "," + std::to_string(esf_seed) : "") +
           (colour == ColourParams{}
                ? ""
                : ";colour=" + std::string(ColourSpaceName(colour.space)) + colour.BinsText());
}

namespace {

const char* KeypointModeName(KeypointMode mode) {
    return mode == KeypointMode::kNearestToCentre ? "nearest-to-centre" : "nearest-to-centroid";
}

}  // namespace

std::vector<std::pair<std::string, std::string>> FeatureParams::Fields() const {
    return {
        {"voxel_size", NumberText(voxel_size)},
        {"keypoint_mode", KeypointModeName(keypoint_mode)},
        {"normal_radius", NumberText(normal_radius)},
        {"image_width", std::to_string(image_width)},
        {"support_length", NumberText(support_length)},
        {"support_angle_cos", NumberText(support_angle_cos)},
        {"min_points", std::to_string(min_points)},
        {"esf", esf ? "true" : "false"},
        {"esf_samples", std::to_string(esf_samples)},
        {"esf_seed", std::to_string(esf_seed)},
        {"colour_space", ColourSpaceName(colour.space)},
        {"colour_bins", colour.BinsText()},
    };
}

bool FeatureParams::Set(std::string_view name, std::string_view value) {
    const std::string what = "feature parameter " + std::string(name);
    if (name == "voxel_size") {
        voxel_size = ParseNumber<float>(what, value);
    } else if (name == "keypoint_mode") {
        if (value == "nearest-to-centroid") {
            keypoint_mode = KeypointMode::kNearestToCentroid;
        } else if (value == "nearest-to-centre") {
            keypoint_mode = KeypointMode::kNearestToCentre;
        } else {
            throw InvalidArgument(what + ": " + Quoted(value) +
                                  " is not nearest-to-centroid or nearest-to-centre");
        }
    } else if (name == "normal_radius") {
        normal_radius = ParseNumber<float>(what, value);
    } else if (name == "image_width") {
        image_width = ParseNumber<int>(what, value);
    } else if (name == "support_length") {
        support_length = ParseNumber<float>(what, value);
    } else if (name == "support_angle_cos") {
        support_angle_cos = ParseNumber<float>(what, value);
    } else if (name == "min_points") {
        min_points = ParseNumber<int>(what, value);
    } else if (name == "esf") {
        if (value != "true" && value != "false") {
            throw InvalidArgument(what + ": " + Quoted(value) + " is not true or false");
        }
        esf = value == "true";
    } else if (name == "esf_samples") {
        esf_samples = ParseNumber<int>(what, value);
    } else if (name == "esf_seed") {
        esf_seed = ParseNumber<std::uint64_t>(what, value);
    } else if (name == "colour_space") {
        colour.space = ParseColourSpace(what, value);
    } else if (name == "colour_bins") {
        colour.SetBins(what, value);
    } else {
        return false;
    }
    return true;
}

ViewFeatures ExtractFeatures(const io::PointCloud& cloud, const FeatureParams& params) {
    params.Validate();
    if (cloud.size() < static_cast<std::size_t>(params.min_points)) {
        throw InvalidInput("cloud has " + std::to_string(cloud.size()) +
                           " points, fewer than the " + std::to_string(params.min_points) +
                           " the feature pipeline needs (min_points)");
    }
    const std::span<const Eigen::Vector3f> points(cloud.points);
    const PointIndex index(points);
    const std::vector<std::uint32_t> keypoints =
        VoxelKeypoints(points, index, params.voxel_size, params.keypoint_mode);

    const SpinImageParams spin{params.image_width, params.support_length, params.support_angle_cos};
    // Normals only where the spin images read them (NaN elsewhere, never read).
    std::vector<std::uint32_t> needed;
    if (spin.support_angle_cos > 0.0f) {
        std::vector<char> used(points.size(), 0);
        std::vector<std::uint32_t> support;
        for (const std::uint32_t k : keypoints) {
            used[k] = 1;
            index.RadiusSearch(points[k], spin.support_length, support);
            for (const std::uint32_t j : support) used[j] = 1;
        }
        for (std::size_t i = 0; i < used.size(); ++i) {
            if (used[i]) needed.push_back(static_cast<std::uint32_t>(i));
        }
    } else {
        needed = keypoints;
    }
    const std::vector<Eigen::Vector3f> needed_normals = EstimateNormals(
        points, index, needed, params.normal_radius, cloud.sensor_origin, params.threads);
    std::vector<Eigen::Vector3f> normals(
        points.size(), Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
    for (std::size_t i = 0; i < needed.size(); ++i) normals[needed[i]] = needed_normals[i];

    ViewFeatures features;
    features.spin_images = SpinImages(points, normals, index, keypoints, spin, params.threads);
    features.keypoints.resize(static_cast<Eigen::Index>(keypoints.size()), 3);
    for (std::size_t k = 0; k < keypoints.size(); ++k) {
        features.keypoints.row(static_cast<Eigen::Index>(k)) = points[keypoints[k]].transpose();
    }
    features.colour = ColourHistogram(cloud, params.colour);
    if (params.esf) features.esf = Esf(cloud, EsfParams{params.esf_samples, 64, params.esf_seed});
    features.radius = ViewRadius(points);
    return features;
}

float ViewRadius(std::span<const Eigen::Vector3f> points) {
    if (points.empty()) return 0.0f;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : points) centroid += p.cast<double>();
    centroid /= static_cast<double>(points.size());
    double squared = 0.0;
    for (const auto& p : points)
        squared = std::max(squared, (p.cast<double>() - centroid).squaredNorm());
    const auto radius = static_cast<float>(std::sqrt(squared));
    return RadiusMeasured(radius) ? radius : 0.0f;  // 0: none (e.g. coordinates near float's limit)
}

}  // namespace oe3d::features
