// PCL 1.13 as the oracle of the table-top segmentation (test only; PCL is never linked into
// the library): the table plane against pcl::SACSegmentation (RANSAC, perpendicular-plane
// model, optimised coefficients) and the clusters against pcl::EuclideanClusterExtraction.
#include <gtest/gtest.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "oe3d/io/cloud_file.h"
#include "oe3d/scene/segmentation.h"
#include "test_data.h"

namespace oe3d::scene {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Eigen::Vector3f>& points) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->reserve(points.size());
    for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    return cloud;
}

class PclOracle : public ::testing::TestWithParam<const char*> {};

// Tolerances: normals within 1 degree, offsets within 5 mm, inlier counts within 3%.
TEST_P(PclOracle, TablePlaneAgreesWithSacSegmentation) {
    const auto path = OE3D_DATA_OR_SKIP(GetParam());
    const io::PointCloud scene = io::LoadCloud(path);
    const SegmentationParams params;
    const Plane ours = FitTablePlane(scene, params);

    const auto cloud = ToPcl(scene.points);
    pcl::SACSegmentation<pcl::PointXYZ> sac;
    sac.setOptimizeCoefficients(true);
    sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    sac.setMethodType(pcl::SAC_RANSAC);
    const Eigen::Vector3f up = UpAxis(scene, params);
    sac.setAxis(up);
    sac.setEpsAngle(params.max_plane_angle_deg * static_cast<float>(M_PI) / 180.0f);
    sac.setDistanceThreshold(params.plane_distance);
    sac.setMaxIterations(1000);
    sac.setInputCloud(cloud);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coefficients;
    sac.segment(inliers, coefficients);
    ASSERT_EQ(coefficients.values.size(), 4u);
    Eigen::Vector4f theirs(coefficients.values[0], coefficients.values[1], coefficients.values[2],
                           coefficients.values[3]);
    theirs /= theirs.head<3>().norm();
    if (theirs.head<3>().dot(ours.normal) < 0.0f) theirs = -theirs;
    const float angle_deg =
        std::acos(std::min(1.0f, theirs.head<3>().dot(ours.normal))) * 180.0f / float(M_PI);
    EXPECT_LT(angle_deg, 1.0f);
    EXPECT_NEAR(theirs[3], ours.d, 0.005f);
    std::size_t our_inliers = 0;
    for (const auto& p : scene.points) {
        our_inliers += std::abs(ours.SignedDistance(p)) <= params.plane_distance ? 1u : 0u;
    }
    const double ratio = static_cast<double>(our_inliers) / inliers.indices.size();
    EXPECT_NEAR(ratio, 1.0, 0.03) << our_inliers << " vs " << inliers.indices.size();
}

// The same points (everything between min_height and max_height above our table) clustered
// by both: the same clusters, exactly.
TEST_P(PclOracle, ClustersEqualEuclideanClusterExtraction) {
    const auto path = OE3D_DATA_OR_SKIP(GetParam());
    const io::PointCloud scene = io::LoadCloud(path);
    const SegmentationParams params;
    const Plane plane = FitTablePlane(scene, params);
    std::vector<Eigen::Vector3f> above;
    for (const auto& p : scene.points) {
        const float h = plane.SignedDistance(p);
        if (h >= params.min_height && h <= params.max_height) above.push_back(p);
    }
    ASSERT_GT(above.size(), 1000u);
    for (const float tolerance : {0.01f, 0.02f}) {
        SCOPED_TRACE(tolerance);
        const int min_size = 50;
        const int max_size = 1000000;
        auto ours = EuclideanClusters(above, tolerance, min_size, max_size);

        const auto cloud = ToPcl(above);
        pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
        tree->setInputCloud(cloud);
        pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
        extraction.setClusterTolerance(tolerance);
        extraction.setMinClusterSize(min_size);
        extraction.setMaxClusterSize(max_size);
        extraction.setSearchMethod(tree);
        extraction.setInputCloud(cloud);
        std::vector<pcl::PointIndices> found;
        extraction.extract(found);
        std::vector<std::vector<int>> theirs;
        for (const auto& cluster : found) {
            std::vector<int> indices(cluster.indices.begin(), cluster.indices.end());
            std::sort(indices.begin(), indices.end());
            theirs.push_back(std::move(indices));
        }
        std::sort(ours.begin(), ours.end());
        std::sort(theirs.begin(), theirs.end());
        ASSERT_EQ(ours.size(), theirs.size());
        EXPECT_EQ(ours, theirs);
    }
}

INSTANTIATE_TEST_SUITE_P(FixtureScenes, PclOracle,
                         ::testing::Values("fixtures/scenes/mosd_test43.pcd",
                                           "mosd_learn/learn33.pcd"));

}  // namespace
}  // namespace oe3d::scene
