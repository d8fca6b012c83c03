// PCL 1.13 as the oracle of the features module: on every view of fixtures/objects and on 20
// views of restaurant20 (the first of each category), compare
//   - the loaded points (io::LoadCloud vs pcl::io::loadPCDFile without its NaN points),
//   - the normals (NormalEstimation, radius 0.05 m, over all points): angle and orientation,
//   - the keypoints (VoxelGrid 0.02 m + the nearest cloud point to each centroid),
//   - the spin images (SpinImageEstimation 8 / 0.09 m) computed from PCL's own keypoints and
//     normals, with and without a support angle: maximum absolute bin difference.
// Built only with OE3D_WITH_PCL_TESTS; PCL is never linked into the library.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include "oe3d/features/keypoints.h"
#include "oe3d/features/normals.h"
#include "oe3d/features/spin_image.h"
#include "oe3d/io/cloud_file.h"
#include "oracle_views.h"
#include "pcl_reference.h"
#include "test_data.h"

namespace oe3d::features {
namespace {

constexpr double kNormalRadius = 0.05;
constexpr float kVoxel = 0.02f;
constexpr float kSupport = 0.09f;

double Angle(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return std::atan2(static_cast<double>(a.cross(b).norm()), static_cast<double>(a.dot(b)));
}

class PclOracle : public ::testing::TestWithParam<std::string> {};

TEST_P(PclOracle, PointsNormalsKeypointsAndSpinImages) {
    const auto path = OE3D_DATA_OR_SKIP(GetParam());
    // Loaded points: ours drop non-finite points, PCL keeps them as NaN (removed here).
    const io::PointCloud cloud = io::LoadCloud(path);
    const pcl_reference::Reference pcl(path.string());
    ASSERT_EQ(cloud.size(), pcl.size());
    const std::vector<float> their_points = pcl.Points();
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        ASSERT_EQ(cloud.points[i], Eigen::Vector3f(&their_points[3 * i])) << "point " << i;
    }
    const auto origin = pcl.SensorOrigin();
    const Eigen::Vector3f viewpoint(origin[0], origin[1], origin[2]);
    EXPECT_EQ(cloud.sensor_origin, viewpoint);

    // Normals at every point.
    const std::vector<float> their_normals_xyz = pcl.Normals(kNormalRadius, 1);
    ASSERT_EQ(their_normals_xyz.size(), 3 * cloud.size());
    std::vector<Eigen::Vector3f> their_normals(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        their_normals[i] = Eigen::Vector3f(&their_normals_xyz[3 * i]);
    }
    const PointIndex index(cloud.points);
    std::vector<std::uint32_t> all(cloud.size());
    std::iota(all.begin(), all.end(), 0u);
    const auto normals = EstimateNormals(cloud.points, index, all, kNormalRadius, viewpoint, 2);
    double worst_angle = 0.0;
    std::size_t nan_count = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3f& theirs = their_normals[i];
        const bool their_nan = theirs.array().isNaN().any();
        ASSERT_EQ(normals[i].array().isNaN().any(), their_nan) << "normal " << i;
        if (their_nan) {
            ++nan_count;
            continue;
        }
        const double angle = Angle(normals[i], theirs);
        worst_angle = std::max(worst_angle, angle);
        EXPECT_LT(angle, 1e-3) << "normal " << i << ": ours " << normals[i].transpose() << ", PCL "
                               << theirs.transpose();
    }

    // Keypoints: VoxelGrid, then the nearest cloud point to each centroid.
    const pcl_reference::Reference::Keypoints theirs = pcl.VoxelKeypoints(kVoxel);
    const std::vector<std::uint32_t>& pcl_keypoints = theirs.indices;
    const auto keypoints =
        VoxelKeypoints(cloud.points, index, kVoxel, KeypointMode::kNearestToCentroid);
    ASSERT_EQ(keypoints.size(), pcl_keypoints.size());
    std::size_t ties = 0;
    for (std::size_t k = 0; k < keypoints.size(); ++k) {
        if (keypoints[k] == pcl_keypoints[k]) continue;
        // A different point is only acceptable at the same distance from PCL's centroid (two
        // points equidistant from the centroid, which PCL's float sum breaks either way).
        const Eigen::Vector3f c(&theirs.centroids[3 * k]);
        const double ours = (cloud.points[keypoints[k]] - c).norm();
        const double their_distance = (cloud.points[pcl_keypoints[k]] - c).norm();
        EXPECT_NEAR(ours, their_distance, 1e-6) << "keypoint " << k;
        ++ties;
    }
    EXPECT_LE(ties, keypoints.size() / 20 + 1);

    // Spin images from PCL's keypoints and normals, without and with a support angle.
    double worst_bins[2] = {0.0, 0.0};
    for (const float support_angle : {0.0f, 0.5f}) {
        const std::vector<float> pcl_images =
            pcl.SpinImages(their_normals_xyz, pcl_keypoints, kSupport, support_angle);
        ASSERT_EQ(pcl_images.size(), 153 * pcl_keypoints.size());
        const FeatureMatrix images = SpinImages(cloud.points, their_normals, index, pcl_keypoints,
                                                {8, kSupport, support_angle}, 2);
        double worst = 0.0;
        for (std::size_t k = 0; k < pcl_keypoints.size(); ++k) {
            for (int b = 0; b < 153; ++b) {
                const float their_bin = pcl_images[153 * k + static_cast<std::size_t>(b)];
                const float our_bin = images(static_cast<Eigen::Index>(k), b);
                // PCL divides 0 by 0 when nothing is in the cylinder; we keep zeros.
                const double difference =
                    std::isnan(their_bin) ? std::abs(our_bin) : std::abs(our_bin - their_bin);
                worst = std::max(worst, difference);
            }
        }
        EXPECT_LT(worst, 1e-6) << "support angle " << support_angle;
        worst_bins[support_angle > 0.0f ? 1 : 0] = worst;
    }
    std::printf(
        "%s: %zu points, %zu NaN normals, worst normal angle %.3g rad, %zu keypoints"
        " (%zu ties), worst bin difference %.3g (support angle 0.5: %.3g)\n",
        GetParam().c_str(), cloud.size(), nan_count, worst_angle, keypoints.size(), ties,
        worst_bins[0], worst_bins[1]);
}

INSTANTIATE_TEST_SUITE_P(Views, PclOracle, ::testing::ValuesIn(OracleViews()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                             std::string name =
                                 std::filesystem::path(param_info.param).stem().string();
                             if (param_info.param.rfind("restaurant20", 0) == 0)
                                 name = "r20_" + name;
                             for (char& c : name) {
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             }
                             return name;
                         });

}  // namespace
}  // namespace oe3d::features
