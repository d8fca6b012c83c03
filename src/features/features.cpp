#include "oe3d/features/features.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/param_table.h"
#include "oe3d/core/error.h"
#include "oe3d/core/text.h"
#include "oe3d/features/colour.h"
#include "oe3d/features/esf.h"
#include "oe3d/features/normals.h"
#include "oe3d/features/point_index.h"
#include "oe3d/features/spin_image.h"

namespace oe3d::features {
namespace {

constexpr int kMaxThreads = 1024;

using F = FeatureParams;
using oe3d::detail::AtLeast;
using oe3d::detail::Choice;
using oe3d::detail::InRange;
using oe3d::detail::Number;
using oe3d::detail::Param;
using oe3d::detail::ParamTable;
using oe3d::detail::Rule;
using oe3d::detail::ShowValue;

constexpr oe3d::detail::EnumName<KeypointMode> kKeypointModes[] = {
    {KeypointMode::kNearestToCentroid, "nearest-to-centroid"},
    {KeypointMode::kNearestToCentre, "nearest-to-centre"},
};

// A length: no object view or scene is larger than 10 metres.
const Rule<float> kMetres = {[](float v) { return v > 0.0f && v <= 10.0f; },
                             "must be in (0, 10] metres"};

// A number field whose check shows the value ("feature parameter image_width = 0: ...").
template <typename T>
Param<F> Shown(std::string name, T F::*member, std::type_identity_t<Rule<T>> rule = {}) {
    return Number(std::move(name), member, std::move(rule), nullptr, ShowValue::kYes);
}

// Every field but threads, in the order Fields() records them.
const ParamTable<FeatureParams>& Table() {
    static const ParamTable<FeatureParams> table(
        "feature parameter",
        {
            Shown("voxel_size", &F::voxel_size, kMetres),
            Choice("keypoint_mode", &F::keypoint_mode, kKeypointModes),
            Shown("normal_radius", &F::normal_radius, kMetres),
            Shown("image_width", &F::image_width, InRange(1, 64)),
            Shown("support_length", &F::support_length, kMetres),
            Shown("support_angle_cos", &F::support_angle_cos,
                  {[](float v) { return v >= 0.0f && v <= 1.0f; }, "must be in [0, 1]"}),
            Shown("min_points", &F::min_points, AtLeast(1, "must be at least 1")),
            Choice("esf", &F::esf, oe3d::detail::kBoolNames),
            Shown("esf_samples", &F::esf_samples,
                  {[](int samples) {
                       try {
                           EsfParams{samples, 64, 1}.Validate();
                           return true;
                       } catch (const InvalidArgument&) {
                           return false;
                       }
                   },
                   "must be in 1..1000000"}),
            Shown("esf_seed", &F::esf_seed),
            {"colour_space",
             [](const F& p) { return ColourSpaceName(p.colour.space); },
             [](F& p, std::string_view text, const std::string& what) {
                 p.colour.space = ParseColourSpace(what, text);
             },
             {}},
            // ColourParams::Validate checks the space and the bins.
            {"colour_bins", [](const F& p) { return p.colour.BinsText(); },
             [](F& p, std::string_view text, const std::string& what) {
                 p.colour.SetBins(what, text);
             },
             [](const F& p, const std::string&) { p.colour.Validate(); }},
        });
    return table;
}

// The cache key's numbers (Key): nine significant digits.
std::string KeyNumber(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", value);
    return text;
}

}  // namespace

void FeatureParams::Validate() const {
    Table().Validate(*this);
    if (threads < 0 || threads > kMaxThreads) {
        throw InvalidArgument("feature parameter threads = " + std::to_string(threads) +
                              ": must be in 0..1024 (0 = every core)");
    }
}

std::string FeatureParams::Key() const {
    return "vs=" + KeyNumber(voxel_size) +
           ";kp=" + (keypoint_mode == KeypointMode::kNearestToCentre ? "centre" : "centroid") +
           ";nr=" + KeyNumber(normal_radius) + ";iw=" + std::to_string(image_width) +
           ";sl=" + KeyNumber(support_length) + ";sac=" + KeyNumber(support_angle_cos) +
           ";min=" + std::to_string(min_points) +
           (esf ? ";esf=" + std::to_string(esf_samples) + "," + std::to_string(esf_seed) : "") +
           (colour == ColourParams{}
                ? ""
                : ";colour=" + std::string(ColourSpaceName(colour.space)) + colour.BinsText());
}

std::vector<std::pair<std::string, std::string>> FeatureParams::Fields() const {
    return Table().Fields(*this);
}

bool FeatureParams::Set(std::string_view name, std::string_view value) {
    return Table().Set(*this, name, value);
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
