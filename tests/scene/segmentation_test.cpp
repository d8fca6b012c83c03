#include "oe3d/scene/segmentation.h"

#include <gtest/gtest.h>
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"

namespace oe3d::scene {
namespace {

// Brute-force oracle: breadth-first search over every pair, as the definition reads.
std::vector<std::vector<int>> BruteForceClusters(const std::vector<Eigen::Vector3f>& points,
                                                 float tolerance, int min_size, int max_size) {
    const float tolerance2 = tolerance * tolerance;
    std::vector<bool> seen(points.size(), false);
    std::vector<std::vector<int>> clusters;
    for (std::size_t s = 0; s < points.size(); ++s) {
        if (seen[s]) continue;
        std::vector<int> cluster{static_cast<int>(s)};
        seen[s] = true;
        for (std::size_t head = 0; head < cluster.size(); ++head) {
            const auto& p = points[static_cast<std::size_t>(cluster[head])];
            for (std::size_t j = 0; j < points.size(); ++j) {
                if (!seen[j] && (points[j] - p).squaredNorm() < tolerance2) {
                    seen[j] = true;
                    cluster.push_back(static_cast<int>(j));
                }
            }
        }
        const auto size = static_cast<int>(cluster.size());
        if (size < min_size || size > max_size) continue;
        std::sort(cluster.begin(), cluster.end());
        clusters.push_back(std::move(cluster));
    }
    std::sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
        return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
    });
    return clusters;
}

struct CloudAdaptor {
    const std::vector<Eigen::Vector3f>& points;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const {
        return points[i][static_cast<Eigen::Index>(dim)];
    }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
        return false;
    }
};

// Second oracle: region growing with nanoflann radius searches (what PCL does with its tree).
std::vector<std::vector<int>> RadiusSearchClusters(const std::vector<Eigen::Vector3f>& points,
                                                   float tolerance, int min_size, int max_size) {
    using Tree =
        nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>,
                                            CloudAdaptor, 3>;
    CloudAdaptor adaptor{points};
    Tree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree.buildIndex();
    std::vector<bool> seen(points.size(), false);
    std::vector<std::vector<int>> clusters;
    std::vector<std::pair<std::uint32_t, float>> found;
    nanoflann::SearchParams search;
    search.sorted = false;
    for (std::size_t s = 0; s < points.size(); ++s) {
        if (seen[s]) continue;
        std::vector<int> cluster{static_cast<int>(s)};
        seen[s] = true;
        for (std::size_t head = 0; head < cluster.size(); ++head) {
            tree.radiusSearch(points[static_cast<std::size_t>(cluster[head])].data(),
                              tolerance * tolerance, found, search);
            for (const auto& [j, d2] : found) {
                if (!seen[j]) {
                    seen[j] = true;
                    cluster.push_back(static_cast<int>(j));
                }
            }
        }
        const auto size = static_cast<int>(cluster.size());
        if (size < min_size || size > max_size) continue;
        std::sort(cluster.begin(), cluster.end());
        clusters.push_back(std::move(cluster));
    }
    std::sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
        return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
    });
    return clusters;
}

std::vector<Eigen::Vector3f> RandomBlobs(std::uint64_t seed, int n, float spread) {
    Rng rng(seed);
    std::vector<Eigen::Vector3f> centres;
    for (int c = 0; c < 6; ++c) {
        centres.emplace_back(static_cast<float>(rng.Uniform() * 0.6 - 0.3),
                             static_cast<float>(rng.Uniform() * 0.6 - 0.3),
                             static_cast<float>(rng.Uniform() * 0.6 + 0.5));
    }
    std::vector<Eigen::Vector3f> points;
    for (int i = 0; i < n; ++i) {
        const auto& c = centres[static_cast<std::size_t>(rng.Below(centres.size()))];
        Eigen::Vector3f p = c;
        for (int axis = 0; axis < 3; ++axis) {
            p[axis] += static_cast<float>((rng.Uniform() - 0.5) * spread);
        }
        points.push_back(p);
    }
    return points;
}

TEST(EuclideanClusters, EqualsBruteForceOnRandomBlobs) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        const auto points = RandomBlobs(seed, 1500, 0.12f);
        for (float tolerance : {0.004f, 0.01f, 0.02f, 0.05f}) {
            SCOPED_TRACE("seed " + std::to_string(seed) + " tolerance " +
                         std::to_string(tolerance));
            const auto expected = BruteForceClusters(points, tolerance, 1, 100000);
            EXPECT_EQ(EuclideanClusters(points, tolerance, 1, 100000), expected);
        }
    }
}

TEST(EuclideanClusters, SizeBoundsDropClustersOutsideThem) {
    const auto points = RandomBlobs(9, 2000, 0.1f);
    const auto all = BruteForceClusters(points, 0.01f, 1, 1 << 30);
    ASSERT_GT(all.size(), 3u);
    const int min_size = 5;
    const auto max_size = static_cast<int>(all[1].size());
    const auto bounded = EuclideanClusters(points, 0.01f, min_size, max_size);
    std::vector<std::vector<int>> expected;
    for (const auto& c : all) {
        const auto size = static_cast<int>(c.size());
        if (size >= min_size && size <= max_size) expected.push_back(c);
    }
    EXPECT_EQ(bounded, expected);
    EXPECT_TRUE(EuclideanClusters({}, 0.01f, 1, 10).empty());
    EXPECT_THROW(EuclideanClusters(points, 0.0f, 1, 10), InvalidArgument);
    EXPECT_THROW(EuclideanClusters(points, NAN, 1, 10), InvalidArgument);
}

TEST(EuclideanClusters, EqualsRadiusSearchOnDenseSurfaces) {
    // Dense sampled spheres touching at random gaps: many pairs near the tolerance.
    Rng rng(3);
    std::vector<Eigen::Vector3f> points;
    for (int s = 0; s < 8; ++s) {
        const Eigen::Vector3f centre(static_cast<float>(s % 4) * 0.105f,
                                     static_cast<float>(s / 4) * 0.11f, 1.0f);
        for (int i = 0; i < 4000; ++i) {
            Eigen::Vector3f d(static_cast<float>(rng.Uniform() - 0.5),
                              static_cast<float>(rng.Uniform() - 0.5),
                              static_cast<float>(rng.Uniform() - 0.5));
            if (d.norm() < 1e-3f) continue;
            points.push_back(centre + d.normalized() * 0.045f);
        }
    }
    for (float tolerance : {0.003f, 0.01f, 0.02f}) {
        SCOPED_TRACE(tolerance);
        EXPECT_EQ(EuclideanClusters(points, tolerance, 10, 1000000),
                  RadiusSearchClusters(points, tolerance, 10, 1000000));
    }
}

// A synthetic table top: a 1 x 0.8 m table 1 m in front of a camera tilted 40 degrees down,
// with a box and a cylinder on it, plus a wall behind the table and a point floating
// outside the table's hull.
struct SyntheticScene {
    io::PointCloud cloud;
    Eigen::Vector3f table_normal;  // toward the camera, in the camera frame
    Eigen::Vector3f wall_normal;
    std::vector<int> box_indices, cylinder_indices;
};

SyntheticScene MakeScene(std::uint64_t seed) {
    Rng rng(seed);
    const auto noise = [&] { return static_cast<float>((rng.Uniform() - 0.5) * 0.004); };
    // World: z up, table top at z = 0. Camera at (0, -0.8, 0.7) looking at (0, 0.1, 0).
    const Eigen::Vector3f eye(0.0f, -0.8f, 0.7f);
    const Eigen::Vector3f forward = (Eigen::Vector3f(0.0f, 0.1f, 0.0f) - eye).normalized();
    const Eigen::Vector3f right = forward.cross(Eigen::Vector3f::UnitZ()).normalized();
    const Eigen::Vector3f down = forward.cross(right);
    Eigen::Matrix3f world_to_camera;
    world_to_camera.row(0) = right;
    world_to_camera.row(1) = down;
    world_to_camera.row(2) = forward;
    SyntheticScene scene;
    const auto add = [&](const Eigen::Vector3f& world, std::vector<int>* indices) {
        if (indices) indices->push_back(static_cast<int>(scene.cloud.points.size()));
        scene.cloud.points.push_back(world_to_camera * (world - eye));
    };
    for (float x = -0.5f; x <= 0.5f; x += 0.005f) {
        for (float y = -0.3f; y <= 0.5f; y += 0.005f) {
            add({x + noise(), y + noise(), noise()}, nullptr);
        }
    }
    // Box 0.1 x 0.08 x 0.12 at (-0.2, 0.1): its top and the two faces toward the camera.
    for (float a = 0.0f; a <= 0.1f; a += 0.004f) {
        for (float b = 0.0f; b <= 0.12f; b += 0.004f) {
            add({-0.25f + a, 0.06f, b}, &scene.box_indices);
            if (b <= 0.08f) add({-0.25f + a, 0.06f + b, 0.12f}, &scene.box_indices);
        }
    }
    // Cylinder r = 0.04, height 0.15 at (0.2, 0.15).
    for (float t = 0.0f; t < 6.2832f; t += 0.05f) {
        for (float h = 0.0f; h <= 0.15f; h += 0.004f) {
            add({0.2f + 0.04f * std::cos(t), 0.15f + 0.04f * std::sin(t), h},
                &scene.cylinder_indices);
        }
    }
    // A wall behind the table (outside its hull) and a point above the floor far away.
    for (float x = -0.5f; x <= 0.5f; x += 0.01f) {
        for (float z = 0.02f; z <= 0.4f; z += 0.01f) add({x, 0.6f, z}, nullptr);
    }
    scene.table_normal = world_to_camera * Eigen::Vector3f::UnitZ();
    scene.wall_normal = world_to_camera * -Eigen::Vector3f::UnitY();
    scene.cloud.width = static_cast<int>(scene.cloud.points.size());
    return scene;
}

class BothSegmenters : public ::testing::TestWithParam<Segmenter> {};

TEST_P(BothSegmenters, FindTheTableAndBothObjectsOfASyntheticScene) {
    const auto scene = MakeScene(5);
    SegmentationParams params;
    params.segmenter = GetParam();
    params.min_cluster_size = 100;
    const auto result = SegmentTableTop(scene.cloud, params);
    EXPECT_GT(result.plane.normal.dot(scene.table_normal), 0.9999f);
    // The camera is 0.7 m above the table.
    EXPECT_NEAR(result.plane.SignedDistance(Eigen::Vector3f::Zero()), 0.7f, 0.002f);
    ASSERT_EQ(result.objects.size(), 2u);
    // The box's bottom rows within min_height of the table are not object points.
    const auto recovered = [&](const std::vector<int>& truth, const SegmentedObject& object) {
        std::size_t common = 0;
        for (int i : object.indices) {
            common += std::binary_search(truth.begin(), truth.end(), i) ? 1u : 0u;
        }
        EXPECT_EQ(common, object.indices.size());  // nothing but the object
        return static_cast<double>(common) / static_cast<double>(truth.size());
    };
    const bool box_first = result.objects[0].indices.front() == scene.box_indices.front() ||
                           std::binary_search(scene.box_indices.begin(), scene.box_indices.end(),
                                              result.objects[0].indices.front());
    const auto& box = result.objects[box_first ? 0 : 1];
    const auto& cylinder = result.objects[box_first ? 1 : 0];
    EXPECT_GT(recovered(scene.box_indices, box), 0.9);
    EXPECT_GT(recovered(scene.cylinder_indices, cylinder), 0.9);
    EXPECT_NEAR(cylinder.height, 0.15f, 0.003f);
    EXPECT_NEAR(box.height, 0.12f, 0.003f);
    EXPECT_EQ(box.cloud.size(), box.indices.size());
    EXPECT_FALSE(box.box.has_value());  // unorganized scene: no image box
}

TEST_P(BothSegmenters, AreDeterministicInTheSeed) {
    const auto scene = MakeScene(6);
    SegmentationParams params;
    params.segmenter = GetParam();
    params.min_cluster_size = 100;
    const auto a = SegmentTableTop(scene.cloud, params);
    const auto b = SegmentTableTop(scene.cloud, params);
    EXPECT_EQ(a.plane.normal, b.plane.normal);
    EXPECT_EQ(a.plane.d, b.plane.d);
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (std::size_t i = 0; i < a.objects.size(); ++i) {
        EXPECT_EQ(a.objects[i].indices, b.objects[i].indices);
    }
}

INSTANTIATE_TEST_SUITE_P(SegmentTableTop, BothSegmenters,
                         ::testing::Values(Segmenter::kEuclidean, Segmenter::kConvex),
                         [](const auto& test) { return SegmenterName(test.param); });

TEST(SegmentTableTop, NamesItsSegmenters) {
    EXPECT_EQ(ParseSegmenter("euclidean"), Segmenter::kEuclidean);
    EXPECT_EQ(ParseSegmenter("convex"), Segmenter::kConvex);
    EXPECT_EQ(SegmenterName(Segmenter::kConvex), "convex");
    EXPECT_THROW(ParseSegmenter("lccp"), InvalidArgument);
    SegmentationParams params;
    params.convex.seed_resolution = params.convex.voxel_resolution / 2;
    EXPECT_THROW(params.Validate(), InvalidArgument);
    params.segmenter = Segmenter::kEuclidean;  // the convex parameters are not used
    EXPECT_NO_THROW(params.Validate());
}

TEST(SegmentTableTop, RespectsTheUpAxisConstraint) {
    const auto scene = MakeScene(7);
    SegmentationParams params;
    // With the wall's normal as the up axis the wall is the only plane allowed.
    params.up = scene.wall_normal;
    params.max_plane_angle_deg = 10.0f;
    params.ransac_iterations = 5000;  // the wall holds a tenth of the points
    const Plane wall = FitTablePlane(scene.cloud, params);
    EXPECT_GT(std::abs(wall.normal.dot(scene.wall_normal)), 0.999f);
    EXPECT_GT(wall.SignedDistance(Eigen::Vector3f::Zero()), 0.0f);  // toward the camera
    params.up = Eigen::Vector3f::Zero();
    params.max_plane_angle_deg = 45.0f;
    EXPECT_GT(FitTablePlane(scene.cloud, params).normal.dot(scene.table_normal), 0.9999f);
}

TEST(SegmentTableTop, RejectsBadInputAndParameters) {
    io::PointCloud tiny;
    tiny.points = {Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitX()};
    EXPECT_THROW(SegmentTableTop(tiny, {}), InvalidInput);
    EXPECT_THROW(SegmentTableTop(io::PointCloud{}, {}), InvalidInput);
    const auto scene = MakeScene(8);
    const auto with = [&](auto change) {
        SegmentationParams params;
        change(params);
        return params;
    };
    EXPECT_THROW(SegmentTableTop(scene.cloud, with([](auto& p) { p.plane_distance = 0; })),
                 InvalidArgument);
    EXPECT_THROW(SegmentTableTop(scene.cloud, with([](auto& p) { p.max_height = -1; })),
                 InvalidArgument);
    EXPECT_THROW(SegmentTableTop(scene.cloud, with([](auto& p) { p.cluster_tolerance = NAN; })),
                 InvalidArgument);
    EXPECT_THROW(SegmentTableTop(scene.cloud, with([](auto& p) { p.min_cluster_size = 0; })),
                 InvalidArgument);
    EXPECT_THROW(SegmentTableTop(scene.cloud, with([](auto& p) { p.max_plane_angle_deg = 120; })),
                 InvalidArgument);
    EXPECT_THROW(SegmentTableTop(scene.cloud, with([](auto& p) { p.up.x() = INFINITY; })),
                 InvalidArgument);
}

TEST(PlaneBasis, IsOrthonormalAndRightHanded) {
    const std::vector<Eigen::Vector3f> normals = {Eigen::Vector3f(0.0f, 0.0f, 1.0f),
                                                  Eigen::Vector3f(0.3f, -0.9f, 0.1f),
                                                  Eigen::Vector3f(-1.0f, 0.0f, 0.0f)};
    for (const auto& n : normals) {
        Plane plane{n.normalized(), 0.3f};
        const auto [u, v] = PlaneBasis(plane);
        EXPECT_NEAR(u.norm(), 1.0f, 1e-6f);
        EXPECT_NEAR(v.norm(), 1.0f, 1e-6f);
        EXPECT_NEAR(u.dot(plane.normal), 0.0f, 1e-6f);
        EXPECT_NEAR(u.cross(v).dot(plane.normal), 1.0f, 1e-6f);
    }
}

}  // namespace
}  // namespace oe3d::scene
