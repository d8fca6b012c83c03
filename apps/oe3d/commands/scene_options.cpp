#include "scene_options.h"

#include <sstream>
#include <vector>

#include "oe3d/core/error.h"

namespace oe3d::cli {

void AddSegmentationOptions(CLI::App& app, SegmentationOptions& options) {
    auto& p = options.params;
    app.add_option("--up", options.up,
                   "Up axis 'x,y,z' in the cloud's frame (default: the camera's vertical)");
    app.add_option("--max-plane-angle", p.max_plane_angle_deg,
                   "Largest angle between the table's normal and the up axis, degrees")
        ->capture_default_str();
    app.add_option("--plane-distance", p.plane_distance, "Table inlier band, metres")
        ->capture_default_str();
    app.add_option("--min-height", p.min_height, "Object points start this high, metres")
        ->capture_default_str();
    app.add_option("--max-height", p.max_height, "Object points end this high, metres")
        ->capture_default_str();
    app.add_option("--segmenter", options.segmenter,
                   "euclidean (clusters of points closer than --cluster-tolerance) or convex "
                   "(splits touching objects at concave edges: supervoxels + LCCP)")
        ->capture_default_str();
    app.add_option("--cluster-tolerance", p.cluster_tolerance,
                   "Clustering distance, metres (euclidean)")
        ->capture_default_str();
    auto& c = p.convex;
    app.add_option("--voxel-resolution", c.voxel_resolution, "Voxel size, metres (convex)")
        ->capture_default_str();
    app.add_option("--seed-resolution", c.seed_resolution,
                   "Supervoxel seed spacing, metres (convex)")
        ->capture_default_str();
    app.add_option("--normal-importance", c.normal_importance,
                   "Supervoxel weight of normals (convex; spatial weight 1)")
        ->capture_default_str();
    app.add_option("--colour-importance", c.colour_importance,
                   "Supervoxel weight of colour (convex)")
        ->capture_default_str();
    app.add_option("--concavity-tolerance", c.concavity_tolerance_deg,
                   "Concave edges flatter than this join, degrees (convex)")
        ->capture_default_str();
    app.add_option("--sanity-criterion", c.sanity_criterion,
                   "Cut edges whose convexity is singular, true/false (convex)")
        ->capture_default_str();
    app.add_option("--step-criterion", c.step_criterion,
                   "Cut parallel patches offset along their normals, true/false (convex)")
        ->capture_default_str();
    app.add_option("--step-tolerance", c.step_tolerance,
                   "Slack of the step criterion, voxels (convex)")
        ->capture_default_str();
    app.add_option("--colour-threshold", c.colour_threshold,
                   "Cut flat edges whose mean colours differ more than this, 0 = off (convex)")
        ->capture_default_str();
    app.add_option("--min-segment-points", c.min_segment_points,
                   "Smaller segments merge into their best neighbour, points (convex)")
        ->capture_default_str();
    app.add_option("--min-cluster-size", p.min_cluster_size, "Smallest object, points")
        ->capture_default_str();
    app.add_option("--max-cluster-size", p.max_cluster_size, "Largest object, points")
        ->capture_default_str();
    app.add_option("--seed", p.seed,
                   "Seed of every random choice: the table's RANSAC (and, with teach --create, "
                   "the new memory's method: agent parameter seed)")
        ->capture_default_str();
}

scene::SegmentationParams SegmentationOptions::Resolve() const {
    scene::SegmentationParams resolved = params;
    resolved.segmenter = scene::ParseSegmenter(segmenter);
    if (!up.empty()) {
        std::vector<float> values;
        std::stringstream stream(up);
        std::string item;
        while (std::getline(stream, item, ',')) {
            try {
                std::size_t used = 0;
                values.push_back(std::stof(item, &used));
                if (used != item.size()) throw std::invalid_argument(item);
            } catch (const std::exception&) {
                throw InvalidArgument("--up " + up + ": expected three numbers x,y,z");
            }
        }
        if (values.size() != 3)
            throw InvalidArgument("--up " + up + ": expected three numbers x,y,z");
        resolved.up = Eigen::Vector3f(values[0], values[1], values[2]);
        if (!resolved.up.allFinite() || resolved.up.norm() == 0.0f) {
            throw InvalidArgument("--up " + up + ": must be a finite non-zero vector");
        }
    }
    resolved.Validate();
    return resolved;
}

}  // namespace oe3d::cli
