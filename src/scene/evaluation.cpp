#include "oe3d/scene/evaluation.h"

#include <charconv>
#include <map>
#include <string_view>

#include "oe3d/core/error.h"

namespace oe3d::scene {

SegmentationScore ScoreSegmentation(const io::PointCloud& scene, const Segmentation& segmentation,
                                    double min_iou, int min_points, LabelUnit unit) {
    if (!scene.has_labels()) {
        throw InvalidInput("scene evaluation: the scene has no label field");
    }
    // Points of each labelled object, and of each (object, segment) intersection.
    const auto target = [unit](std::uint32_t label) {
        return unit == LabelUnit::kObject ? label / 10 : label;
    };
    std::map<std::uint32_t, int> object_points;
    for (std::uint32_t label : scene.labels) {
        if (label >= 10) ++object_points[target(label)];
    }
    const auto segments = segmentation.objects.size();
    std::map<std::uint32_t, std::vector<int>> common;
    for (auto& [object, points] : object_points) common[object].assign(segments, 0);
    for (std::size_t s = 0; s < segments; ++s) {
        for (int i : segmentation.objects[s].indices) {
            const std::uint32_t label = scene.labels.at(static_cast<std::size_t>(i));
            if (label >= 10) ++common[target(label)][s];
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
    score.judged = score.segmented - ignored;
    score.precision = score.judged > 0 ? static_cast<double>(score.matched) / score.judged : 1.0;
    score.recall = score.labelled > 0 ? static_cast<double>(score.recovered) / score.labelled : 1.0;
    return score;
}

std::string MosdGroup(const std::filesystem::path& scene) {
    const std::string stem = scene.stem().string();
    const auto number = [&](std::string_view prefix) {
        if (stem.size() <= prefix.size() || stem.compare(0, prefix.size(), prefix) != 0) return -1;
        int n = -1;
        const char* begin = stem.data() + prefix.size();
        const char* end = stem.data() + stem.size();
        const auto [ptr, error] = std::from_chars(begin, end, n);
        return error == std::errc() && ptr == end ? n : -1;
    };
    if (const int n = number("learn"); n >= 0) {
        if (n <= 16) return "boxes";
        if (n <= 24) return "stacked";
        if (n <= 32) return "occluded";
        if (n <= 44) return "cylindric";
        return "";
    }
    if (const int n = number("test"); n >= 0) {
        if (n <= 15) return "boxes";
        if (n <= 23) return "stacked";
        if (n <= 30) return "occluded";
        if (n <= 42) return "cylindric";
        if (n <= 54) return "mixed";
        if (n <= 65) return "complex";
    }
    return "";
}

}  // namespace oe3d::scene
