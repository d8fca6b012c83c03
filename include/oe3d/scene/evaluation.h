// Segmentation quality against ground-truth labels (the mOSD protocol: Richtsfeld et al.,
// "Segmentation of unknown objects in indoor environments", IROS 2012, as modified in the PCL
// data repository): a labelled object is recovered when some segmented object overlaps it
// with intersection over union (over points) of at least min_iou.
//
// Labels (mOSD): 0 invalid, 1-9 the table, 10 and above object parts, the object being
// label / 10 (merge_object_parts.sh). Two ways to score: per object (label / 10: an occluded
// object seen in two disjoint pieces is one object, which no model-free segmenter can join)
// and per part (every label of 10 and above on its own, mOSD's measure for model-free
// segmenters).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "oe3d/io/point_cloud.h"
#include "oe3d/scene/segmentation.h"

namespace oe3d::scene {

enum class LabelUnit { kObject, kPart };

struct ObjectOverlap {
    std::uint32_t object = 0;  // label / 10 (kObject) or the label (kPart)
    int points = 0;            // points of the labelled object in the scene
    int segment = -1;          // index of the best-overlapping segmented object, -1 if none
    double iou = 0.0;          // with that segment
};

struct SegmentationScore {
    int labelled = 0;        // labelled objects in the scene (with at least min_points points)
    int segmented = 0;       // objects the segmentation returned
    int judged = 0;          // segmented, less the segments matching only ignored objects
    int recovered = 0;       // labelled objects with a segment of IoU >= min_iou
    int matched = 0;         // segments that are some labelled object's match
    double precision = 0.0;  // matched / judged (1 when nothing was judged)
    double recall = 0.0;     // recovered / labelled (1 when nothing was labelled)
    std::vector<ObjectOverlap> objects;  // by object label
};

// Scores `segmentation` of `scene` against the scene's labels, taken as objects or parts.
// Labelled objects with fewer than `min_points` points are ignored (and segments matching
// them are not counted as wrong). Throws InvalidInput when the scene has no labels.
SegmentationScore ScoreSegmentation(const io::PointCloud& scene, const Segmentation& segmentation,
                                    double min_iou = 0.5, int min_points = 1,
                                    LabelUnit unit = LabelUnit::kObject);

// The mOSD group of a scene file by its name: learn0-16 and test0-15 "boxes", learn17-24 and
// test16-23 "stacked", learn25-32 and test24-30 "occluded", learn33-44 and test31-42
// "cylindric", test43-54 "mixed", test55-65 "complex"; "" for any other name.
std::string MosdGroup(const std::filesystem::path& scene);

}  // namespace oe3d::scene
