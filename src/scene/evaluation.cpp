#include "oe3d/scene/evaluation.h"

#include <map>

#include "oe3d/core/error.h"

namespace oe3d::scene {

SegmentationScore ScoreSegmentation(const io::PointCloud& scene, const Segmentation& segmentation,
                                    double min_iou, int min_points) {
    if (!scene.has_labels()) {
        throw InvalidInput("scene evaluation: the scene has no label field");
    }
    // Points of each labelled object, and of each (object, segment) intersection.
    std::map<std::uint32_t, int> object_points;
    for (std::uint32_t label : scene.labels) {
        if (label >= 10) ++object_points[label / 10];
    }
    const auto segments = segmentation.objects.size();
    std::map<std::uint32_t, std::vector<int>> common;
    for (auto& [object, points] : object_points) common[object].assign(segments, 0);
    for (std::size_t s = 0; s < segments; ++s) {
        for (int i : segmentation.objects[s].indices) {
            const std::uint32_t label = scene.labels.at(static_cast<std::size_t>(i));
            if (label >= 10) ++common[label / 10][s];
        }
    }
    SegmentationScore score;
    score.segmented = static_cast<int>(segments);
    std::vector<bool> matched(segments, false);
    std::vector<bool> ignored_match(segments, false);
    for (const auto& [object, points] : object_points) {
        ObjectOverlap overlap;
        overlap.object = object;
        overlap.points = points;
        for (std::size_t s = 0; s < segments; ++s) {
            const int intersection = common[object][s];
            if (intersection == 0) continue;
            const auto segment_size = static_cast<int>(segmentation.objects[s].indices.size());
            const double iou = static_cast<double>(intersection) /
                               static_cast<double>(points + segment_size - intersection);
            if (iou > overlap.iou) {
                overlap.iou = iou;
                overlap.segment = static_cast<int>(s);
            }
        }
        const bool counted = points >= min_points;
        const bool found = overlap.segment >= 0 && overlap.iou >= min_iou;
        if (found)
            (counted ? matched : ignored_match)[static_cast<std::size_t>(overlap.segment)] = true;
        if (counted) {
            ++score.labelled;
            if (found) ++score.recovered;
            score.objects.push_back(overlap);
        }
    }
    int ignored = 0;
    for (std::size_t s = 0; s < segments; ++s) {
        if (matched[s])
            ++score.matched;
        else if (ignored_match[s])
            ++ignored;
    }
    const int judged = score.segmented - ignored;
    score.precision = judged > 0 ? static_cast<double>(score.matched) / judged : 1.0;
    score.recall = score.labelled > 0 ? static_cast<double>(score.recovered) / score.labelled : 1.0;
    return score;
}

}  // namespace oe3d::scene
