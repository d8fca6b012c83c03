#include "oe3d/features/keypoints.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "test_clouds.h"

namespace oe3d::features {
namespace {

// An independent, slow statement of pcl::VoxelGrid + nearest point: cells by float product
// with the float inverse leaf size, ordered z, y, x (PCL's idx = x + y dx + z dx dy), centroid
// or centre, then the nearest point of the whole cloud by a linear scan.
std::vector<std::uint32_t> BruteForceKeypoints(const std::vector<Eigen::Vector3f>& points,
                                               float leaf, KeypointMode mode) {
    const float inverse = 1.0f / leaf;
    std::map<std::tuple<long, long, long>, std::vector<std::uint32_t>> cells;
    for (std::uint32_t i = 0; i < points.size(); ++i) {
        const auto cell = [&](int d) {
            return static_cast<long>(std::floor(points[i][d] * inverse));
        };
        cells[{cell(2), cell(1), cell(0)}].push_back(i);
    }
    std::vector<std::uint32_t> keypoints;
    for (const auto& [cell, members] : cells) {
        Eigen::Vector3d target = Eigen::Vector3d::Zero();
        if (mode == KeypointMode::kNearestToCentroid) {
            for (const auto m : members) target += points[m].cast<double>();
            target /= static_cast<double>(members.size());
        } else {
            target = Eigen::Vector3d(static_cast<double>(std::get<2>(cell)) + 0.5,
                                     static_cast<double>(std::get<1>(cell)) + 0.5,
                                     static_cast<double>(std::get<0>(cell)) + 0.5) *
                     static_cast<double>(leaf);
        }
        const Eigen::Vector3f t = target.cast<float>();
        std::uint32_t best = 0;
        float best_d = testing::SquaredDistance(points[0], t);
        for (std::uint32_t i = 1; i < points.size(); ++i) {
            const float d = testing::SquaredDistance(points[i], t);
            if (d < best_d) {
                best = i;
                best_d = d;
            }
        }
        keypoints.push_back(best);
    }
    return keypoints;
}

TEST(VoxelKeypoints, KnownLayout) {
    // Voxel 1 m: cell (0,0,0) holds four points on the diagonal, (1,0,0) and (0,1,0) one each.
    const std::vector<Eigen::Vector3f> points = {{0.1f, 0.1f, 0.1f}, {0.15f, 0.15f, 0.15f},
                                                 {0.2f, 0.2f, 0.2f}, {0.7f, 0.7f, 0.7f},
                                                 {0.5f, 1.5f, 0.5f}, {1.5f, 0.5f, 0.5f}};
    const PointIndex index(points);
    // Centroid 0.2875: nearest is 0.2 (index 2). Centre 0.5: nearest is 0.7 (index 3). PCL's
    // order is x fastest: (0,0,0), (1,0,0), (0,1,0).
    EXPECT_EQ(VoxelKeypoints(points, index, 1.0f, KeypointMode::kNearestToCentroid),
              (std::vector<std::uint32_t>{2, 5, 4}));
    EXPECT_EQ(VoxelKeypoints(points, index, 1.0f, KeypointMode::kNearestToCentre),
              (std::vector<std::uint32_t>{3, 5, 4}));
}

TEST(VoxelKeypoints, CellIsTheFloatProductWithTheInverseLeafSize) {
    // x = float(5 * 0.02f) = 0.099999994: x / 0.02f rounds to 5, but PCL multiplies by
    // 1 / 0.02f and gets 4.9999..., so x shares cell 4 with the point at 0.09.
    const float leaf = 0.02f;
    const float x = static_cast<float>(5.0 * static_cast<double>(leaf));
    ASSERT_EQ(std::floor(x / leaf), 5.0f);
    ASSERT_EQ(std::floor(x * (1.0f / leaf)), 4.0f);
    const std::vector<Eigen::Vector3f> points = {{x, 0.0f, 0.0f}, {0.09f, 0.0f, 0.0f}};
    const PointIndex index(points);
    EXPECT_EQ(VoxelKeypoints(points, index, leaf, KeypointMode::kNearestToCentroid).size(), 1u);
}

TEST(VoxelKeypoints, MatchesBruteForceOnRandomClouds) {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
        // Centred on the origin, so negative cells and PCL's minimum bound are exercised.
        auto points = testing::RandomBox(4000, 0.5f, seed);
        for (auto& p : points) p += Eigen::Vector3f(0.013f, -0.2f, 1.1f);
        const PointIndex index(points);
        for (const float leaf : {0.01f, 0.02f, 0.05f, 0.3f}) {
            for (const auto mode :
                 {KeypointMode::kNearestToCentroid, KeypointMode::kNearestToCentre}) {
                const auto got = VoxelKeypoints(points, index, leaf, mode);
                const auto expected = BruteForceKeypoints(points, leaf, mode);
                ASSERT_EQ(got.size(), expected.size());
                for (std::size_t k = 0; k < got.size(); ++k) {
                    if (got[k] != expected[k]) {
                        ADD_FAILURE() << "seed " << seed << " leaf " << leaf << " mode "
                                      << static_cast<int>(mode) << " k " << k << " got "
                                      << points[got[k]].transpose() << " expected "
                                      << points[expected[k]].transpose();
                    }
                }
            }
        }
    }
}

TEST(VoxelKeypoints, OneKeypointPerOccupiedVoxelAndEmptyCloud) {
    auto points = testing::PlaneGrid(20, 0.01f, 0.5f);              // 0.2 m square, on a 0.01 grid
    for (auto& p : points) p += Eigen::Vector3f(0.5f, 0.5f, 0.0f);  // inside the cell (0, 0, 0)
    const PointIndex index(points);
    const auto keypoints = VoxelKeypoints(points, index, 1.0f, KeypointMode::kNearestToCentroid);
    ASSERT_EQ(keypoints.size(), 1u);
    const std::vector<Eigen::Vector3f> none;
    const PointIndex empty(none);
    EXPECT_TRUE(VoxelKeypoints(none, empty, 0.02f, KeypointMode::kNearestToCentroid).empty());
}

}  // namespace
}  // namespace oe3d::features
