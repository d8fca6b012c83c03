// Object segmentation by local convexity: locally convex connected patches (LCCP; S. C. Stein,
// M. Schoeler, J. Papon and F. Woergoetter, "Object Partitioning using Local Convexity", CVPR
// 2014) over supervoxels (J. Papon, A. Abramov, M. Schoeler and F. Woergoetter, "Voxel Cloud
// Connectivity Segmentation - Supervoxels for Point Clouds", CVPR 2013).
//
// Objects are bounded by concave edges (where one object stands on or leans against another,
// or on the table) and their own surfaces are joined by convex or nearly flat edges:
//  1. the points are binned in voxels (voxel_resolution); each voxel's normal is the least
//     squares normal of the points in it and its 26 neighbours, oriented toward the viewpoint;
//  2. supervoxels (small surface patches): seeds on a grid of seed_resolution; each patch
//     grows over the 26-connected voxels in order of the feature distance
//        spatial_importance * |x - c| / seed_resolution + normal_importance * (1 - n . n_c)
//        + colour_importance * |rgb - rgb_c| / sqrt(3)      (rgb in [0, 1])
//     to its centre c (a voxel is taken by the first patch that reaches it, so every patch is
//     connected); refinement_iterations times the centres move to their patch's mean;
//     voxels no seed reaches within 1.5 seed_resolution start patches of their own;
//  3. the patch adjacency graph: two patches are adjacent when some voxels of theirs are;
//  4. each edge is classified (ClassifyConnection) from the patches' centroids x and normals n
//     (least squares over the patch's points): with d = (x_a - x_b) / |x_a - x_b| the edge is
//     convex when n_a . d - n_b . d > 0 (Stein et al. eq. 3), else concave; the sanity
//     criterion (eq. 6) rejects an edge whose d lies within theta(beta) = 60 / (1 + exp(-0.25
//     (beta - 25))) degrees of the normals' intersection line n_a x n_b, beta the angle between
//     the normals (side-by-side patches whose convexity the centroids cannot tell); concave
//     edges with beta under concavity_tolerance_deg are kept (noise, smoothly curved insides);
//     the step criterion (PCL's smoothness check) rejects parallel patches offset along their
//     normals; optionally colour rejects nearly coplanar edges between patches of different
//     colour (where geometry cannot decide);
//  5. segments: the connected components of the graph of kept edges;
//  6. segments under min_segment_points points are merged into the neighbour they share the
//     most voxel contacts with, smallest first, until none is left that has a neighbour;
//  7. given the table plane, small segments that hang on the side of a larger neighbour
//     without reaching the table (handles of mugs and pots, which meet their body at a
//     concave edge) are merged into it (hang_height, hang_ratio).
//
// Why supervoxels and not region growing on the image grid: one code path for organized and
// unorganized clouds, patch sizes in metres whatever the distance to the sensor, and a few
// thousand voxels instead of tens of thousands of pixels.
//
// Threading: pure functions of their arguments; they may run on many threads.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace oe3d::scene {

// Defaults chosen on the 45 mOSD learn scenes (docs/scene.md), one set for every scene.
struct ConvexParams {
    float voxel_resolution = 0.0075f;       // metres
    float seed_resolution = 0.03f;          // metres
    float spatial_importance = 1.0f;        // supervoxel distance weights
    float normal_importance = 4.0f;         //
    float colour_importance = 1.0f;         //
    int refinement_iterations = 2;          // re-centring rounds of the supervoxels
    float concavity_tolerance_deg = 35.0f;  // concave edges flatter than this are kept
    bool sanity_criterion = true;
    bool step_criterion = true;
    float step_tolerance = 0.5f;    // voxels of slack in the step criterion
    float colour_threshold = 0.0f;  // > 0: cut flat edges whose mean colours differ this much
    float colour_flat_deg = 10.0f;  // ... "flat": normals within this angle
    int min_segment_points = 300;   // smaller segments merge into their best neighbour
    // Handles (ConvexSegments with a table): a segment whose lowest point is more than
    // hang_height above the table, with fewer than hang_ratio times the points of the
    // neighbour it shares the most contacts with, and less than half of its points over that
    // neighbour's footprint (the 2-D convex hull of its points projected onto the table) hangs
    // on the neighbour's side and is merged into it. 0 = off.
    float hang_height = 0.02f;  // metres
    float hang_ratio = 0.25f;

    // Throws InvalidArgument naming the parameter when a value cannot work.
    void Validate() const;
};

// A surface patch (supervoxel).
struct Patch {
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  // unit, toward the viewpoint
    Eigen::Vector3f colour = Eigen::Vector3f::Zero();   // mean rgb in [0, 1]
    int points = 0;
};

struct PatchEdge {
    int a = 0;  // a < b
    int b = 0;
    int contacts = 0;  // pairs of 26-adjacent voxels, one of each patch
};

struct PatchGraph {
    std::vector<int> patch_of_point;  // per input point
    std::vector<Patch> patches;
    std::vector<PatchEdge> edges;  // sorted by (a, b)
};

enum class Connection {
    kConvex,       // kept
    kFlatConcave,  // concave but within concavity_tolerance_deg: kept
    kConcave,      // cut
    kSingular,     // failed the sanity criterion: cut
    kStep,         // parallel patches offset along their normals: cut
    kColour,       // flat, but of different colour: cut
};

inline bool Joins(Connection c) {
    return c == Connection::kConvex || c == Connection::kFlatConcave;
}
std::string ConnectionName(Connection c);

// Supervoxels of `points` (steps 1-3). `colours` is empty or one RGB per point. Dim of
// patch_of_point: (points).
PatchGraph BuildPatchGraph(std::span<const Eigen::Vector3f> points,
                           std::span<const std::array<std::uint8_t, 3>> colours,
                           const Eigen::Vector3f& viewpoint, const ConvexParams& params);

// Step 4 for one edge. Symmetric in a and b.
Connection ClassifyConnection(const Patch& a, const Patch& b, const ConvexParams& params);

// Steps 5-6: the segment of every patch, 0 .. segments - 1 (numbered by first patch).
std::vector<int> MergePatches(const PatchGraph& graph, const ConvexParams& params);

// The whole method: segments of `points` with min_size to max_size points each, largest first
// (ties: smallest first index), each segment's indices ascending (the EuclideanClusters
// contract). `table`, when given, is the supporting plane (n, d) with n . x + d = 0, |n| = 1,
// n toward the objects (step 7).
std::vector<std::vector<int>> ConvexSegments(
    std::span<const Eigen::Vector3f> points, std::span<const std::array<std::uint8_t, 3>> colours,
    const Eigen::Vector3f& viewpoint, const ConvexParams& params, int min_size, int max_size,
    const std::optional<Eigen::Vector4f>& table = std::nullopt);

}  // namespace oe3d::scene
