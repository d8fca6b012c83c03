#include "oe3d/features/normals.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <numeric>

#include "test_clouds.h"

namespace oe3d::features {
namespace {

double AngleBetween(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

std::vector<std::uint32_t> All(std::size_t n) {
    std::vector<std::uint32_t> all(n);
    std::iota(all.begin(), all.end(), 0u);
    return all;
}

TEST(Normals, TiltedPlaneGivesItsNormalTowardTheViewpoint) {
    // A 0.3 m grid on z = 1, rotated 30 degrees about (1, 1, 0): every normal is the rotated z
    // axis, pointing toward the origin (the viewpoint).
    const Eigen::Matrix3f rotation =
        Eigen::AngleAxisf(0.5236f, Eigen::Vector3f(1, 1, 0).normalized()).toRotationMatrix();
    auto points = testing::PlaneGrid(31, 0.01f, 0.0f);
    for (auto& p : points) p = rotation * p + Eigen::Vector3f(0.1f, 0.0f, 1.0f);
    const Eigen::Vector3f expected = -(rotation * Eigen::Vector3f::UnitZ());
    ASSERT_LT(expected.dot(Eigen::Vector3f(0.1f, 0.0f, 1.0f)), 0.0f);  // faces the origin
    const PointIndex index(points);
    const auto normals =
        EstimateNormals(points, index, All(points.size()), 0.05, Eigen::Vector3f::Zero(), 1);
    for (const auto& n : normals) {
        EXPECT_LT(AngleBetween(n, expected), 1e-5);
        EXPECT_NEAR(n.norm(), 1.0f, 1e-6f);
    }
}

TEST(Normals, SphereNormalsAreRadialAndFlipTowardTheViewpoint) {
    const Eigen::Vector3f centre(0.0f, 0.0f, 1.0f);
    const auto points = testing::RandomSphere(20000, 0.1f, centre, 3);
    const PointIndex index(points);
    const Eigen::Vector3f viewpoint(0.0f, 0.0f, 0.0f);
    const auto normals = EstimateNormals(points, index, All(points.size()), 0.02, viewpoint, 2);
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Eigen::Vector3f radial = (points[i] - centre).normalized();
        // Radius 0.02 on a 0.1 sphere: the PCA normal is radial to within a small angle.
        EXPECT_LT(std::min(AngleBetween(normals[i], radial), AngleBetween(normals[i], -radial)),
                  0.02);
        EXPECT_GE((viewpoint - points[i]).dot(normals[i]), 0.0f);
    }
}

TEST(Normals, MatchEigenSolverOnRandomNeighbourhoods) {
    // Anisotropic random blobs: the normal is the eigenvector of the smallest eigenvalue.
    for (std::uint64_t seed = 1; seed <= 200; ++seed) {
        auto points = testing::RandomBox(40, 0.02f, seed);
        Rng rng(1000 + seed);
        Eigen::Matrix3f shear = Eigen::Matrix3f::Identity();
        for (int k = 0; k < 9; ++k)
            shear(k / 3, k % 3) += static_cast<float>(0.6 * rng.Uniform() - 0.3);
        for (auto& p : points) {
            p = shear * Eigen::Vector3f(p.x(), p.y(), 0.1f * p.z()) +
                Eigen::Vector3f(0.3f, 0.2f, 1.0f);
        }
        const Eigen::Vector3f normal = PlaneNormal(points, All(points.size()));
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& p : points) mean += p.cast<double>();
        mean /= static_cast<double>(points.size());
        Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
        for (const auto& p : points) {
            const Eigen::Vector3d d = p.cast<double>() - mean;
            covariance += d * d.transpose();
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
        const Eigen::Vector3f expected = solver.eigenvectors().col(0).cast<float>();
        EXPECT_LT(std::min(AngleBetween(normal, expected), AngleBetween(normal, -expected)), 1e-4)
            << "seed " << seed;
    }
}

TEST(Normals, FewerThanThreeNeighboursOrCoincidentPointsGiveNaN) {
    const std::vector<Eigen::Vector3f> points = {{0, 0, 1}, {0.001f, 0, 1}, {5, 5, 5},
                                                 {5, 5, 5}, {5, 5, 5},      {5, 5, 5}};
    const PointIndex index(points);
    const auto normals =
        EstimateNormals(points, index, All(points.size()), 0.01, Eigen::Vector3f::Zero(), 1);
    EXPECT_TRUE(normals[0].array().isNaN().all());  // two points within the radius
    EXPECT_TRUE(normals[1].array().isNaN().all());
    EXPECT_TRUE(normals[2].array().isNaN().all());  // four coincident points
}

TEST(Normals, FlipFollowsPcl) {
    const Eigen::Vector3f n(0, 0, 1);
    EXPECT_EQ(FlipTowardViewpoint(n, {0, 0, 1}, {0, 0, 0}), Eigen::Vector3f(0, 0, -1));
    EXPECT_EQ(FlipTowardViewpoint(n, {0, 0, -1}, {0, 0, 0}), n);
    EXPECT_EQ(FlipTowardViewpoint(n, {1, 0, 0}, {0, 0, 0}), n);  // perpendicular: unchanged
}

TEST(Normals, IndependentOfThreadCount) {
    const auto points = testing::RandomSphere(5000, 0.1f, {0, 0, 1}, 5);
    const PointIndex index(points);
    const auto one = EstimateNormals(points, index, All(points.size()), 0.03, {0, 0, 0}, 1);
    const auto two = EstimateNormals(points, index, All(points.size()), 0.03, {0, 0, 0}, 2);
    const auto many = EstimateNormals(points, index, All(points.size()), 0.03, {0, 0, 0}, 7);
    for (std::size_t i = 0; i < points.size(); ++i) {
        EXPECT_EQ(one[i], two[i]);
        EXPECT_EQ(one[i], many[i]);
    }
}

}  // namespace
}  // namespace oe3d::features
