#include "oe3d/features/point_index.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "test_clouds.h"

namespace oe3d::features {
namespace {

using testing::SquaredDistance;

TEST(PointIndex, RadiusSearchMatchesBruteForce) {
    const auto points = testing::RandomBox(3000, 1.0f, 7);
    const PointIndex index(points);
    const auto queries = testing::RandomBox(50, 1.2f, 8);
    std::vector<std::uint32_t> found;
    for (const auto& q : queries) {
        for (const double radius : {0.01, 0.1, 0.3}) {
            index.RadiusSearch(q, radius, found);
            std::sort(found.begin(), found.end());
            std::vector<std::uint32_t> expected;
            const float r2 = static_cast<float>(radius * radius);
            for (std::uint32_t i = 0; i < points.size(); ++i) {
                if (SquaredDistance(q, points[i]) < r2) expected.push_back(i);
            }
            EXPECT_EQ(found, expected) << "radius " << radius;
        }
    }
}

TEST(PointIndex, NearestMatchesBruteForceWithTiesToSmallestIndex) {
    auto points = testing::RandomBox(2000, 1.0f, 11);
    // Exact duplicates: the nearest must be the smallest index among them.
    points.push_back(points[5]);
    points.insert(points.begin(), points[100]);  // duplicate of old 100 (now 101) at index 0
    const PointIndex index(points);
    auto queries = testing::RandomBox(200, 1.0f, 12);
    queries.push_back(points[6]);
    queries.push_back(points[101]);
    for (const auto& q : queries) {
        std::uint32_t best = 0;
        for (std::uint32_t i = 1; i < points.size(); ++i) {
            if (SquaredDistance(q, points[i]) < SquaredDistance(q, points[best])) best = i;
        }
        EXPECT_EQ(index.Nearest(q), best);
    }
    EXPECT_EQ(index.Nearest(points[101]), 0u);
}

TEST(PointIndex, EmptyIndexFindsNothing) {
    const std::vector<Eigen::Vector3f> none;
    const PointIndex index(none);
    std::vector<std::uint32_t> found{1, 2, 3};
    index.RadiusSearch(Eigen::Vector3f::Zero(), 1.0, found);
    EXPECT_TRUE(found.empty());
    EXPECT_EQ(index.size(), 0u);
}

}  // namespace
}  // namespace oe3d::features
