#include "oe3d/features/spin_image.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "test_clouds.h"

namespace oe3d::features {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The textbook spin image by a direct loop over every point, in double: alpha = |d x n|,
// beta = d . n (n = the keypoint's normal; a NaN normal puts every point on the axis, as PCL's
// clamped cosine does), inside the cylinder alpha < R, |beta| < R with R = SL / sqrt(2),
// spread bilinearly, the last row and column clamped, then divided by the sum.
Eigen::VectorXd DirectSpinImage(const std::vector<Eigen::Vector3f>& points,
                                const std::vector<Eigen::Vector3f>& normals, std::size_t key,
                                const SpinImageParams& params) {
    const int w = params.image_width;
    const double radius = static_cast<double>(params.support_length) / std::sqrt(2.0);
    const double bin = radius / w;
    Eigen::MatrixXd image = Eigen::MatrixXd::Zero(w + 1, 2 * w + 1);
    const Eigen::Vector3d p = points[key].cast<double>();
    const Eigen::Vector3d n = normals[key].cast<double>();
    for (std::size_t j = 0; j < points.size(); ++j) {
        const Eigen::Vector3d d = points[j].cast<double>() - p;
        if (d.norm() == 0.0) continue;
        if (params.support_angle_cos > 0.0f) {
            const double c = n.dot(normals[j].cast<double>());
            if (!std::isnan(c) && std::abs(c) < params.support_angle_cos) continue;
        }
        double alpha = d.cross(n).norm();
        double beta = d.dot(n);
        if (n.array().isNaN().any()) {
            alpha = 0.0;
            beta = d.norm();
        }
        if (alpha >= radius || std::abs(beta) >= radius) continue;
        const double u = alpha / bin;
        const double v = beta / bin + w;
        const int i = std::min(static_cast<int>(std::floor(u)), w - 1);
        const int k = std::min(static_cast<int>(std::floor(v)), 2 * w - 1);
        const double a = u - i;
        const double b = v - k;
        image(i, k) += (1 - a) * (1 - b);
        image(i + 1, k) += a * (1 - b);
        image(i, k + 1) += (1 - a) * b;
        image(i + 1, k + 1) += a * b;
    }
    if (image.sum() > 0) image /= image.sum();
    Eigen::VectorXd flat(image.size());
    for (int r = 0; r < image.rows(); ++r) {
        for (int c = 0; c < image.cols(); ++c) flat(r * image.cols() + c) = image(r, c);
    }
    return flat;
}

std::vector<Eigen::Vector3f> RandomUnitNormals(std::size_t n, std::uint64_t seed) {
    auto normals = testing::RandomBox(n, 2.0f, seed);
    for (auto& v : normals) v.normalize();
    return normals;
}

double MaxDifference(const FeatureMatrix& images, const std::vector<Eigen::Vector3f>& points,
                     const std::vector<Eigen::Vector3f>& normals,
                     const std::vector<std::uint32_t>& keypoints, const SpinImageParams& params) {
    double worst = 0.0;
    for (std::size_t k = 0; k < keypoints.size(); ++k) {
        const Eigen::VectorXd expected = DirectSpinImage(points, normals, keypoints[k], params);
        const Eigen::VectorXd got =
            images.row(static_cast<Eigen::Index>(k)).transpose().cast<double>();
        worst = std::max(worst, (got - expected).cwiseAbs().maxCoeff());
    }
    return worst;
}

TEST(SpinImages, OneNeighbourSpreadsOverFourKnownBins) {
    // Keypoint at the origin with normal z, one point at alpha = 0.02, beta = 0.01. The bin is
    // 0.09 / 8 / sqrt(2) = 0.00795495 m: alpha / bin = 2.51416, beta / bin = 1.25708, so the
    // bins are rows 2-3, columns 9-10 (8 + 1) with a = 0.51416, b = 0.25708.
    const std::vector<Eigen::Vector3f> points = {{0, 0, 0}, {0.02f, 0, 0.01f}};
    const std::vector<Eigen::Vector3f> normals = {{0, 0, 1}, {0, 0, 1}};
    const PointIndex index(points);
    const std::vector<std::uint32_t> keys = {0};
    const FeatureMatrix image = SpinImages(points, normals, index, keys, {}, 1);
    ASSERT_EQ(image.cols(), 153);
    const double a = 0.51416, b = 0.25708;
    EXPECT_NEAR(image(0, 2 * 17 + 9), (1 - a) * (1 - b), 1e-4);
    EXPECT_NEAR(image(0, 2 * 17 + 10), (1 - a) * b, 1e-4);
    EXPECT_NEAR(image(0, 3 * 17 + 9), a * (1 - b), 1e-4);
    EXPECT_NEAR(image(0, 3 * 17 + 10), a * b, 1e-4);
    EXPECT_NEAR(image.sum(), 1.0f, 1e-6f);
    EXPECT_EQ((image.array() != 0.0f).count(), 4);
}

TEST(SpinImages, MatchTheDirectLoopOnRandomClouds) {
    const auto points = testing::RandomBox(3000, 0.25f, 21);
    const auto normals = RandomUnitNormals(points.size(), 22);
    const PointIndex index(points);
    std::vector<std::uint32_t> keypoints;
    for (std::uint32_t k = 0; k < points.size(); k += 37) keypoints.push_back(k);
    for (const int width : {1, 4, 8, 16}) {
        for (const float support : {0.03f, 0.09f}) {
            const SpinImageParams params{width, support, 0.0f};
            const FeatureMatrix images = SpinImages(points, normals, index, keypoints, params, 2);
            ASSERT_EQ(images.cols(), params.Bins());
            // Our bins follow PCL's float arithmetic (alpha from the float cosine); with bins
            // of 1.3 mm (IW 16, SL 0.03) that is a few 1e-6 from the double textbook value.
            // The 1e-6 match with PCL itself is checked in pcl/pcl_oracle_test.cpp.
            EXPECT_LT(MaxDifference(images, points, normals, keypoints, params), 1e-5)
                << "IW " << width << " SL " << support;
            for (Eigen::Index r = 0; r < images.rows(); ++r) {
                EXPECT_NEAR(images.row(r).sum(), 1.0f, 1e-5f);
            }
        }
    }
}

TEST(SpinImages, SupportAngleSkipsPointsWithDistantNormals) {
    const auto points = testing::RandomBox(2000, 0.2f, 31);
    auto normals = RandomUnitNormals(points.size(), 32);
    for (std::size_t i = 0; i < normals.size(); i += 50)
        normals[i] = Eigen::Vector3f::Constant(kNaN);
    const PointIndex index(points);
    std::vector<std::uint32_t> keypoints;
    for (std::uint32_t k = 1; k < points.size(); k += 41) keypoints.push_back(k);
    for (const float cos : {0.3f, 0.8f}) {
        const SpinImageParams params{8, 0.09f, cos};
        const FeatureMatrix images = SpinImages(points, normals, index, keypoints, params, 1);
        EXPECT_LT(MaxDifference(images, points, normals, keypoints, params), 1e-6) << cos;
        // Different from ignoring the support angle.
        const FeatureMatrix all =
            SpinImages(points, normals, index, keypoints, {8, 0.09f, 0.0f}, 1);
        EXPECT_GT((images - all).cwiseAbs().maxCoeff(), 1e-3f);
    }
}

TEST(SpinImages, NaNNormalPutsEveryPointOnTheAxisAsPcl) {
    const auto points = testing::RandomBox(1000, 0.1f, 41);
    std::vector<Eigen::Vector3f> normals(points.size(), Eigen::Vector3f::Constant(kNaN));
    const PointIndex index(points);
    const std::vector<std::uint32_t> keypoints = {0, 10, 500};
    const SpinImageParams params;
    const FeatureMatrix images = SpinImages(points, normals, index, keypoints, params, 1);
    EXPECT_LT(MaxDifference(images, points, normals, keypoints, params), 1e-6);
    // alpha = 0 and beta = distance >= 0: only row 0, from column IW on.
    for (Eigen::Index r = 0; r < images.rows(); ++r) {
        EXPECT_NEAR(images.row(r).sum(), 1.0f, 1e-5f);
        for (int bin = 0; bin < params.Bins(); ++bin) {
            if (bin / 17 >= 1 || bin % 17 < 8) {
                EXPECT_EQ(images(r, bin), 0.0f) << bin;
            }
        }
    }
}

TEST(SpinImages, NothingInTheCylinderGivesZeros) {
    // The only other point is inside the search sphere (0.08 < 0.09) but outside the cylinder
    // (alpha = 0.08 > 0.09 / sqrt(2)); PCL would return 0 / 0 = NaN here.
    const std::vector<Eigen::Vector3f> points = {{0, 0, 0}, {0.08f, 0, 0}, {0, 0, 0}};
    const std::vector<Eigen::Vector3f> normals(3, Eigen::Vector3f::UnitZ());
    const PointIndex index(points);
    const std::vector<std::uint32_t> keys = {0};
    const FeatureMatrix image = SpinImages(points, normals, index, keys, {}, 1);
    EXPECT_EQ(image.cwiseAbs().maxCoeff(), 0.0f);
}

TEST(SpinImages, IndependentOfThreadCount) {
    const auto points = testing::RandomSphere(8000, 0.08f, {0, 0, 1}, 51);
    const auto normals = RandomUnitNormals(points.size(), 52);
    const PointIndex index(points);
    std::vector<std::uint32_t> keypoints;
    for (std::uint32_t k = 0; k < points.size(); k += 29) keypoints.push_back(k);
    const SpinImageParams params;
    const FeatureMatrix one = SpinImages(points, normals, index, keypoints, params, 1);
    for (const int threads : {2, 3, 0}) {
        const FeatureMatrix other = SpinImages(points, normals, index, keypoints, params, threads);
        EXPECT_TRUE((one.array() == other.array()).all()) << threads << " threads";
    }
}

}  // namespace
}  // namespace oe3d::features
