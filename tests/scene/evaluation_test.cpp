#include "oe3d/scene/evaluation.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/io/cloud_file.h"
#include "test_data.h"

namespace oe3d::scene {
namespace {

TEST(ScoreSegmentation, CountsRecoveredObjectsByIntersectionOverUnion) {
    io::PointCloud scene;
    // Labels: table (1), object 2 (parts 20, 21), object 3 (30), invalid (0).
    scene.labels = {1, 1, 20, 20, 21, 21, 30, 30, 30, 30, 0};
    scene.points.assign(scene.labels.size(), Eigen::Vector3f::Zero());
    Segmentation segmentation;
    segmentation.objects.resize(3);
    segmentation.objects[0].indices = {2, 3, 4};        // object 2: IoU 3/4
    segmentation.objects[1].indices = {6, 7, 0, 1, 5};  // object 3: IoU 2/7 (+ object 2's 5)
    segmentation.objects[2].indices = {8};              // object 3: IoU 1/4
    const auto score = ScoreSegmentation(scene, segmentation);
    EXPECT_EQ(score.labelled, 2);
    EXPECT_EQ(score.segmented, 3);
    EXPECT_EQ(score.recovered, 1);
    EXPECT_EQ(score.matched, 1);
    EXPECT_DOUBLE_EQ(score.recall, 0.5);
    EXPECT_DOUBLE_EQ(score.precision, 1.0 / 3.0);
    ASSERT_EQ(score.objects.size(), 2u);
    EXPECT_EQ(score.objects[0].object, 2u);
    EXPECT_EQ(score.objects[0].segment, 0);
    EXPECT_DOUBLE_EQ(score.objects[0].iou, 0.75);
    EXPECT_EQ(score.objects[1].segment, 1);
    EXPECT_DOUBLE_EQ(score.objects[1].iou, 2.0 / 7.0);
    // Ignoring small labelled objects also ignores the segments that match them.
    const auto large = ScoreSegmentation(scene, segmentation, 0.5, 5);
    EXPECT_EQ(large.labelled, 0);
    EXPECT_DOUBLE_EQ(large.precision, 0.0);  // the two other segments match nothing
    scene.labels.clear();
    EXPECT_THROW(ScoreSegmentation(scene, segmentation), InvalidInput);
}

// Per part, every label of 10 and above is scored on its own: the segment holding both parts
// of object 2 matches neither (IoU 2/4 with 20 at min_iou 0.6), the one holding part 30 does.
TEST(ScoreSegmentation, ScoresPartsOnTheirOwn) {
    io::PointCloud scene;
    scene.labels = {1, 20, 20, 21, 21, 30, 30, 30, 0};
    scene.points.assign(scene.labels.size(), Eigen::Vector3f::Zero());
    Segmentation segmentation;
    segmentation.objects.resize(2);
    segmentation.objects[0].indices = {1, 2, 3, 4};
    segmentation.objects[1].indices = {5, 6, 7};
    const auto parts = ScoreSegmentation(scene, segmentation, 0.6, 1, LabelUnit::kPart);
    EXPECT_EQ(parts.labelled, 3);
    EXPECT_EQ(parts.recovered, 1);
    EXPECT_EQ(parts.matched, 1);
    EXPECT_EQ(parts.judged, 2);
    ASSERT_EQ(parts.objects.size(), 3u);
    EXPECT_EQ(parts.objects[0].object, 20u);
    EXPECT_DOUBLE_EQ(parts.objects[0].iou, 0.5);
    EXPECT_EQ(parts.objects[2].object, 30u);
    const auto objects = ScoreSegmentation(scene, segmentation, 0.6, 1, LabelUnit::kObject);
    EXPECT_EQ(objects.labelled, 2);
    EXPECT_EQ(objects.recovered, 2);
    EXPECT_DOUBLE_EQ(objects.precision, 1.0);
}

TEST(MosdGroup, NamesTheGroupsOfTheLearnAndTestSets) {
    EXPECT_EQ(MosdGroup("a/learn0.pcd"), "boxes");
    EXPECT_EQ(MosdGroup("learn16.pcd"), "boxes");
    EXPECT_EQ(MosdGroup("learn17.pcd"), "stacked");
    EXPECT_EQ(MosdGroup("learn32.pcd"), "occluded");
    EXPECT_EQ(MosdGroup("learn33.pcd"), "cylindric");
    EXPECT_EQ(MosdGroup("learn44.pcd"), "cylindric");
    EXPECT_EQ(MosdGroup("learn45.pcd"), "");
    EXPECT_EQ(MosdGroup("test43.pcd"), "mixed");
    EXPECT_EQ(MosdGroup("test65.pcd"), "complex");
    EXPECT_EQ(MosdGroup("learnx.pcd"), "");
    EXPECT_EQ(MosdGroup("milk.pcd"), "");
}

struct MosdScene {
    const char* name;
    const char* kind;
};

// The 12 labelled table-top scenes of mOSD's learn set.
const MosdScene kMosd[] = {
    {"learn0", "boxes"},      {"learn5", "boxes"},      {"learn10", "boxes"},
    {"learn17", "stacked"},   {"learn20", "stacked"},   {"learn23", "stacked"},
    {"learn25", "occluded"},  {"learn28", "occluded"},  {"learn31", "occluded"},
    {"learn33", "cylinders"}, {"learn38", "cylinders"}, {"learn44", "cylinders"},
};

// Golden figures of the Euclidean segmenter at its default parameters (docs/scene.md): boxes and
// cylinders standing apart are recovered; stacked boxes merge (one cluster per stack) and occluded
// objects split (one cluster per visible part), as Euclidean clustering must.
TEST(ScoreSegmentation, RecoversTheObjectsOfTheMosdLearnScenes) {
    const auto root = OE3D_DATA_OR_SKIP("mosd_learn");
    SegmentationParams euclidean;
    euclidean.segmenter = Segmenter::kEuclidean;
    std::map<std::string, std::array<int, 4>> by_kind;  // labelled, recovered, segmented, matched
    std::printf("scene    kind       objects  segments  IoU>=0.5  precision  recall\n");
    for (const auto& [name, kind] : kMosd) {
        SCOPED_TRACE(name);
        const auto cloud = io::LoadCloud(root / (std::string(name) + ".pcd"));
        const auto score = ScoreSegmentation(cloud, SegmentTableTop(cloud, euclidean));
        std::printf("%-8s %-10s %7d %9d %9d %10.2f %7.2f\n", name, kind, score.labelled,
                    score.segmented, score.recovered, score.precision, score.recall);
        for (const std::string& k : {std::string(kind), std::string("all")}) {
            auto& sums = by_kind[k];
            sums[0] += score.labelled;
            sums[1] += score.recovered;
            sums[2] += score.segmented;
            sums[3] += score.matched;
        }
        // Whatever is segmented on these scenes is (part of) an object: every labelled object
        // has a segment overlapping it.
        for (const auto& object : score.objects) EXPECT_GE(object.segment, 0);
    }
    const auto recall = [&](const std::string& k) {
        return static_cast<double>(by_kind[k][1]) / by_kind[k][0];
    };
    const auto precision = [&](const std::string& k) {
        return static_cast<double>(by_kind[k][3]) / by_kind[k][2];
    };
    for (const auto& [k, sums] : by_kind) {
        std::printf("%-19s %7d %9d %9d %10.2f %7.2f\n", k.c_str(), sums[0], sums[2], sums[1],
                    precision(k), recall(k));
    }
    EXPECT_EQ(recall("boxes"), 1.0);
    EXPECT_EQ(precision("boxes"), 1.0);
    EXPECT_GE(recall("cylinders"), 0.9);
    EXPECT_GE(precision("cylinders"), 0.75);
    EXPECT_GE(recall("all"), 0.8);
    EXPECT_GE(precision("all"), 0.8);
}

}  // namespace
}  // namespace oe3d::scene
