#include "oe3d/scene/convex_segmentation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/scene/evaluation.h"
#include "oe3d/scene/segmentation.h"
#include "test_data.h"

namespace oe3d::scene {
namespace {

Patch MakePatch(Eigen::Vector3f centroid, Eigen::Vector3f normal, int points = 100) {
    Patch patch;
    patch.centroid = centroid;
    patch.normal = normal.normalized();
    patch.points = points;
    return patch;
}

// z up, the viewer in front (-y) and above. A box's top (normal +z) and front (normal -y)
// meet at a convex edge along x; a box's front and the table (normal +z) at a concave one.
TEST(ClassifyConnection, TellsConvexEdgesFromConcaveOnes) {
    const ConvexParams params;
    const Patch top = MakePatch({0.0f, 0.015f, 0.0f}, {0, 0, 1});
    const Patch front = MakePatch({0.0f, 0.0f, -0.015f}, {0, -1, 0});
    EXPECT_EQ(ClassifyConnection(top, front, params), Connection::kConvex);
    EXPECT_EQ(ClassifyConnection(front, top, params), Connection::kConvex);
    // The table in front of the box's front face, below it: concave.
    const Patch table = MakePatch({0.0f, -0.015f, -0.03f}, {0, 0, 1});
    const Patch low_front = MakePatch({0.0f, 0.0f, -0.015f}, {0, -1, 0});
    EXPECT_EQ(ClassifyConnection(table, low_front, params), Connection::kConcave);
    EXPECT_EQ(ClassifyConnection(low_front, table, params), Connection::kConcave);
    EXPECT_FALSE(Joins(Connection::kConcave));
    EXPECT_TRUE(Joins(Connection::kConvex));
}

// Two patches of a bowl's inside, 10 degrees apart: concave, kept under a 25 degree tolerance
// and cut under a 5 degree one.
TEST(ClassifyConnection, KeepsConcaveEdgesFlatterThanTheTolerance) {
    ConvexParams params;
    const float half = 5.0f * 3.14159265f / 180.0f;
    // A circle of radius 0.2 around (0, 0, 0.2): the inside faces its centre.
    const Eigen::Vector3f centre(0.0f, 0.0f, 0.2f);
    const Eigen::Vector3f pa(0.2f * std::sin(-half), 0.0f, 0.2f - 0.2f * std::cos(-half));
    const Eigen::Vector3f pb(0.2f * std::sin(half), 0.0f, 0.2f - 0.2f * std::cos(half));
    const Patch a = MakePatch(pa, centre - pa);
    const Patch b = MakePatch(pb, centre - pb);
    params.concavity_tolerance_deg = 25.0f;
    EXPECT_EQ(ClassifyConnection(a, b, params), Connection::kFlatConcave);
    params.concavity_tolerance_deg = 5.0f;
    EXPECT_EQ(ClassifyConnection(a, b, params), Connection::kConcave);
    // The outside of the same circle is convex whatever the tolerance.
    const Patch oa = MakePatch(pa, pa - centre);
    const Patch ob = MakePatch(pb, pb - centre);
    EXPECT_EQ(ClassifyConnection(oa, ob, params), Connection::kConvex);
}

// Stein et al.'s singular case: two patches whose normals differ a lot but that lie side by
// side along the line where their planes meet, so the centroids cannot tell convex from
// concave. The sanity criterion cuts the edge; without it the edge counts as convex.
TEST(ClassifyConnection, SanityCriterionCutsSingularConfigurations) {
    ConvexParams params;
    params.step_criterion = false;
    // Normals 60 degrees apart about the x axis; the centroids offset along x (their planes'
    // intersection line) with a small convex tilt.
    const Eigen::Vector3f na(0.0f, -std::sin(0.5236f), std::cos(0.5236f));
    const Eigen::Vector3f nb(0.0f, std::sin(0.5236f), std::cos(0.5236f));
    const Patch a = MakePatch({-0.02f, -0.002f, 0.0f}, na);
    const Patch b = MakePatch({0.02f, 0.002f, 0.0f}, nb);
    params.sanity_criterion = true;
    EXPECT_EQ(ClassifyConnection(a, b, params), Connection::kSingular);
    params.sanity_criterion = false;
    EXPECT_NE(ClassifyConnection(a, b, params), Connection::kSingular);
    // The same normals with the centroids across the intersection line: a real edge.
    params.sanity_criterion = true;
    const Patch c = MakePatch({0.0f, -0.02f, 0.0f}, na);
    const Patch d = MakePatch({0.0f, 0.02f, 0.0f}, nb);
    EXPECT_EQ(ClassifyConnection(c, d, params), Connection::kConvex);
}

// Parallel patches offset along their normals (a step between two box fronts) are cut by the
// step criterion; on one plane they join.
TEST(ClassifyConnection, StepCriterionCutsParallelOffsetPatches) {
    ConvexParams params;
    const Patch a = MakePatch({0.0f, 0.0f, 0.0f}, {0, -1, 0});
    const Patch b = MakePatch({0.025f, -0.02f, 0.0f}, {0, -1, 0});
    const Patch c = MakePatch({0.03f, 0.0f, 0.0f}, {0, -1, 0});
    EXPECT_EQ(ClassifyConnection(a, b, params), Connection::kStep);
    EXPECT_TRUE(Joins(ClassifyConnection(a, c, params)));
    params.step_criterion = false;
    EXPECT_TRUE(Joins(ClassifyConnection(a, b, params)));
}

TEST(ClassifyConnection, ColourCutsOnlyFlatEdgesAndOnlyWhenAsked) {
    ConvexParams params;
    Patch a = MakePatch({0.0f, 0.0f, 0.0f}, {0, -1, 0});
    Patch b = MakePatch({0.03f, 0.0f, 0.0f}, {0, -1, 0});
    a.colour = {0.9f, 0.1f, 0.1f};
    b.colour = {0.1f, 0.1f, 0.9f};
    EXPECT_TRUE(Joins(ClassifyConnection(a, b, params)));
    params.colour_threshold = 0.3f;
    EXPECT_EQ(ClassifyConnection(a, b, params), Connection::kColour);
    b.colour = {0.8f, 0.15f, 0.1f};
    EXPECT_TRUE(Joins(ClassifyConnection(a, b, params)));
}

// A chain 0 -convex- 1 -concave- 2 -convex- 3, and a small patch 4 touching 3 (5 contacts)
// and 0 (1 contact) across concave edges: two segments, 4 merged into 3's.
TEST(MergePatches, JoinsConvexEdgesAndMergesSmallSegmentsIntoTheirBestNeighbour) {
    ConvexParams params;
    params.min_segment_points = 50;
    PatchGraph graph;
    // Box A's top and front (convex), box B's side standing on A's top (concave), B's top.
    graph.patches = {
        MakePatch({0.0f, 0.015f, 0.0f}, {0, 0, 1}),         // 0: A top
        MakePatch({0.0f, 0.0f, -0.015f}, {0, -1, 0}),       // 1: A front
        MakePatch({0.0f, 0.04f, 0.015f}, {0, -1, 0}),       // 2: B front, on A's top
        MakePatch({0.0f, 0.055f, 0.03f}, {0, 0, 1}),        // 3: B top
        MakePatch({0.0f, 0.072f, 0.015f}, {0, -1, 0}, 10),  // 4: a small patch behind B
    };
    graph.edges = {{0, 1, 10}, {0, 2, 10}, {0, 4, 1}, {2, 3, 10}, {3, 4, 5}};
    ASSERT_EQ(ClassifyConnection(graph.patches[0], graph.patches[1], params), Connection::kConvex);
    ASSERT_EQ(ClassifyConnection(graph.patches[0], graph.patches[2], params), Connection::kConcave);
    ASSERT_EQ(ClassifyConnection(graph.patches[2], graph.patches[3], params), Connection::kConvex);
    ASSERT_FALSE(Joins(ClassifyConnection(graph.patches[3], graph.patches[4], params)));
    ASSERT_FALSE(Joins(ClassifyConnection(graph.patches[0], graph.patches[4], params)));
    const auto segment = MergePatches(graph, params);
    ASSERT_EQ(segment.size(), 5u);
    EXPECT_EQ(segment[0], segment[1]);
    EXPECT_NE(segment[1], segment[2]);
    EXPECT_EQ(segment[2], segment[3]);
    EXPECT_EQ(segment[3], segment[4]);
    EXPECT_EQ(*std::max_element(segment.begin(), segment.end()), 1);
    // Without the clean-up the small patch stays alone.
    params.min_segment_points = 0;
    const auto raw = MergePatches(graph, params);
    EXPECT_EQ(std::set<int>(raw.begin(), raw.end()).size(), 3u);
}

// Points on the faces of axis-aligned boxes that a viewer in front (-y) and above sees.
struct Scene {
    std::vector<Eigen::Vector3f> points;
    std::vector<int> owner;  // box of each point
};

void AddFace(Scene& scene, int box, const Eigen::Vector3f& origin, const Eigen::Vector3f& u,
             const Eigen::Vector3f& v, Rng& rng, float step = 0.003f) {
    const float lu = u.norm();
    const float lv = v.norm();
    for (float a = 0.0f; a <= lu; a += step) {
        for (float b = 0.0f; b <= lv; b += step) {
            Eigen::Vector3f p = origin + u * (a / lu) + v * (b / lv);
            for (int axis = 0; axis < 3; ++axis) {
                p[axis] += static_cast<float>((rng.Uniform() - 0.5) * 0.001);
            }
            scene.points.push_back(p);
            scene.owner.push_back(box);
        }
    }
}

// The fraction of each segment's points owned by its most common box, and the number of
// segments holding more than `share` of some box.
void ExpectOneSegmentPerBox(const Scene& scene, const std::vector<std::vector<int>>& segments,
                            int boxes) {
    ASSERT_EQ(segments.size(), static_cast<std::size_t>(boxes));
    std::set<int> seen;
    for (const auto& segment : segments) {
        std::vector<int> count(static_cast<std::size_t>(boxes), 0);
        for (int i : segment)
            ++count[static_cast<std::size_t>(scene.owner[static_cast<std::size_t>(i)])];
        const auto best = std::max_element(count.begin(), count.end());
        EXPECT_GT(*best, 0.97 * static_cast<double>(segment.size()));
        seen.insert(static_cast<int>(best - count.begin()));
    }
    EXPECT_EQ(seen.size(), static_cast<std::size_t>(boxes));
}

const Eigen::Vector3f kViewpoint(0.1f, -0.8f, 0.6f);

TEST(ConvexSegments, SplitsTwoTouchingBoxesOfDifferentHeights) {
    Rng rng(1);
    Scene scene;
    // Box 0: [0, 0.1] x [0, 0.1] x [0, 0.1]; box 1: [0.1, 0.2] x [-0.02, 0.1] x [0, 0.15].
    AddFace(scene, 0, {0, 0, 0.1f}, {0.1f, 0, 0}, {0, 0.1f, 0}, rng);             // top
    AddFace(scene, 0, {0, 0, 0.01f}, {0.1f, 0, 0}, {0, 0, 0.09f}, rng);           // front
    AddFace(scene, 1, {0.1f, -0.02f, 0.15f}, {0.1f, 0, 0}, {0, 0.12f, 0}, rng);   // top
    AddFace(scene, 1, {0.1f, -0.02f, 0.01f}, {0.1f, 0, 0}, {0, 0, 0.14f}, rng);   // front
    AddFace(scene, 1, {0.1f, 0.003f, 0.1f}, {0, 0.097f, 0}, {0, 0, 0.05f}, rng);  // side over 0
    const auto segments = ConvexSegments(scene.points, {}, kViewpoint, {}, 100, 1000000);
    ExpectOneSegmentPerBox(scene, segments, 2);
}

TEST(ConvexSegments, SplitsABoxStandingOnABox) {
    Rng rng(2);
    Scene scene;
    // Box 0: [0, 0.2] x [0, 0.15] x [0, 0.1]; box 1: [0.04, 0.16] x [0.03, 0.12] x [0.1, 0.18].
    AddFace(scene, 0, {0, 0, 0.1f}, {0.2f, 0, 0}, {0, 0.03f, 0}, rng);              // top, in front
    AddFace(scene, 0, {0, 0.03f, 0.1f}, {0.04f, 0, 0}, {0, 0.12f, 0}, rng);         // top, left
    AddFace(scene, 0, {0.16f, 0.03f, 0.1f}, {0.04f, 0, 0}, {0, 0.12f, 0}, rng);     // top, right
    AddFace(scene, 0, {0, 0, 0.01f}, {0.2f, 0, 0}, {0, 0, 0.09f}, rng);             // front
    AddFace(scene, 1, {0.04f, 0.03f, 0.18f}, {0.12f, 0, 0}, {0, 0.09f, 0}, rng);    // top
    AddFace(scene, 1, {0.04f, 0.03f, 0.103f}, {0.12f, 0, 0}, {0, 0, 0.077f}, rng);  // front
    const auto segments = ConvexSegments(scene.points, {}, kViewpoint, {}, 100, 1000000);
    ExpectOneSegmentPerBox(scene, segments, 2);
}

TEST(ConvexSegments, KeepsACylinderWhole) {
    Rng rng(3);
    Scene scene;
    for (float t = 3.3f; t < 6.1f; t += 0.04f) {
        for (float h = 0.01f; h <= 0.15f; h += 0.003f) {
            scene.points.emplace_back(0.04f * std::cos(t), 0.04f * std::sin(t), h);
            scene.owner.push_back(0);
        }
    }
    AddFace(scene, 0, {-0.028f, -0.028f, 0.15f}, {0.056f, 0, 0}, {0, 0.056f, 0}, rng);
    const auto segments = ConvexSegments(scene.points, {}, kViewpoint, {}, 100, 1000000);
    ASSERT_EQ(segments.size(), 1u);
    EXPECT_EQ(segments[0].size(), scene.points.size());
}

TEST(ConvexSegments, IsDeterministicAndValidatesItsInput) {
    Rng rng(4);
    Scene scene;
    AddFace(scene, 0, {0, 0, 0.1f}, {0.1f, 0, 0}, {0, 0.1f, 0}, rng);
    AddFace(scene, 0, {0, 0, 0.01f}, {0.1f, 0, 0}, {0, 0, 0.09f}, rng);
    const auto a = ConvexSegments(scene.points, {}, kViewpoint, {}, 1, 1000000);
    const auto b = ConvexSegments(scene.points, {}, kViewpoint, {}, 1, 1000000);
    EXPECT_EQ(a, b);
    EXPECT_TRUE(ConvexSegments({}, {}, kViewpoint, {}, 1, 10).empty());
    ConvexParams bad;
    bad.voxel_resolution = 0.0f;
    EXPECT_THROW(ConvexSegments(scene.points, {}, kViewpoint, bad, 1, 10), InvalidArgument);
    bad = {};
    bad.seed_resolution = NAN;
    EXPECT_THROW(ConvexSegments(scene.points, {}, kViewpoint, bad, 1, 10), InvalidArgument);
    const std::vector<std::array<std::uint8_t, 3>> too_few(3);
    EXPECT_THROW(ConvexSegments(scene.points, too_few, kViewpoint, {}, 1, 10), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::scene

namespace oe3d::scene {
namespace {

// Real mOSD learn scenes (labels: object = label / 10, parts = labels of 10 and above).
struct Scored {
    io::PointCloud cloud;
    Segmentation segmentation;
    // The segment holding most of the points labelled `label` (object or part), and the
    // fraction of those points it holds.
    std::pair<int, double> Best(std::uint32_t label, LabelUnit unit) const {
        std::map<int, int> count;
        int total = 0;
        std::vector<int> segment_of(cloud.size(), -1);
        for (std::size_t s = 0; s < segmentation.objects.size(); ++s) {
            for (int i : segmentation.objects[s].indices) {
                segment_of[static_cast<std::size_t>(i)] = static_cast<int>(s);
            }
        }
        for (std::size_t i = 0; i < cloud.size(); ++i) {
            const std::uint32_t l =
                unit == LabelUnit::kObject ? cloud.labels[i] / 10 : cloud.labels[i];
            if (cloud.labels[i] < 10 || l != label) continue;
            ++total;
            if (segment_of[i] >= 0) ++count[segment_of[i]];
        }
        std::pair<int, double> best{-1, 0.0};
        for (const auto& [s, c] : count) {
            if (c > best.second * total) best = {s, static_cast<double>(c) / total};
        }
        return best;
    }
};

Scored Segment(const std::string& name, const SegmentationParams& params) {
    const auto path = oe3d::testing::FindData("mosd_learn/" + name + ".pcd");
    Scored scored;
    if (!path) return scored;
    scored.cloud = io::LoadCloud(*path);
    scored.segmentation = SegmentTableTop(scored.cloud, params);
    return scored;
}

SegmentationParams WithSegmenter(Segmenter segmenter) {
    SegmentationParams params;
    params.segmenter = segmenter;
    return params;
}

// Every object of `name` recovered (IoU >= 0.8) by its own segment; Euclidean clustering
// recovers at most `euclidean_recovers` of them (the objects touch).
void ExpectEveryObjectSplit(const std::string& name, int objects, int euclidean_recovers) {
    const auto scored = Segment(name, {});
    const auto convex = ScoreSegmentation(scored.cloud, scored.segmentation, 0.8);
    EXPECT_EQ(convex.labelled, objects);
    EXPECT_EQ(convex.recovered, objects);
    std::set<int> segments;
    for (const auto& o : convex.objects) segments.insert(o.segment);
    EXPECT_EQ(segments.size(), static_cast<std::size_t>(objects));
    const auto euclidean = ScoreSegmentation(
        scored.cloud, SegmentTableTop(scored.cloud, WithSegmenter(Segmenter::kEuclidean)), 0.8);
    EXPECT_LE(euclidean.recovered, euclidean_recovers);
}

// learn21: a box lying on the table pressed against a standing box, a third box on top of it.
TEST(ConvexOnMosd, SplitsTwoTouchingBoxesInLearn21) {
    OE3D_DATA_OR_SKIP("mosd_learn/learn21.pcd");
    ExpectEveryObjectSplit("learn21", 3, 1);
}

// learn17: a box standing on a box.
TEST(ConvexOnMosd, SplitsABoxOnABoxInLearn17) {
    OE3D_DATA_OR_SKIP("mosd_learn/learn17.pcd");
    ExpectEveryObjectSplit("learn17", 2, 1);
}

// learn38: the basin (object 5) and its front handle (part 51, labelled apart because it is
// disjoint from the body in the image). The handle meets the body at a concave edge, so LCCP
// alone cuts it off; the hanging-segment step puts it back with its body.
TEST(ConvexOnMosd, KeepsTheBasinsHandleWithItsBodyInLearn38) {
    OE3D_DATA_OR_SKIP("mosd_learn/learn38.pcd");
    const auto scored = Segment("learn38", {});
    const auto [body, body_share] = scored.Best(50, LabelUnit::kPart);
    const auto [handle, handle_share] = scored.Best(51, LabelUnit::kPart);
    ASSERT_GE(body, 0);
    EXPECT_GT(body_share, 0.9);
    EXPECT_EQ(handle, body);
    EXPECT_GT(handle_share, 0.8);
    // Without step 7 the handle is a segment of its own.
    SegmentationParams no_hanging;
    no_hanging.convex.hang_ratio = 0.0f;
    const auto cut = Segment("learn38", no_hanging);
    EXPECT_NE(cut.Best(51, LabelUnit::kPart).first, cut.Best(50, LabelUnit::kPart).first);
}

}  // namespace
}  // namespace oe3d::scene
