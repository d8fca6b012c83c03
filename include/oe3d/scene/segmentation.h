// Table-top scene segmentation: the objects standing on a table, one segmented view per object
// (the input of the paper's system, Kasaei IROS 2019 section V-C, and of its predecessors
// Oliveira et al. 2016 and Kasaei et al. 2018, whose perception pipelines segment the table
// and cluster the points above it).
//
// Pipeline:
//  1. the dominant plane, by RANSAC (Fischler and Bolles, 1981) on a seeded random sample of
//     the scene, restricted to planes whose normal is within max_plane_angle_deg of the up
//     axis; refined by least squares (PCA of its inliers in the whole scene);
//  2. the table: the plane's inliers, and its 2-D convex hull in the plane;
//  3. object points: those above the plane (on the camera's side) by min_height to max_height
//     whose projection falls inside the hull;
//  4. the objects, by one of two segmenters (SegmentationParams::segmenter):
//     - kConvex (the default): locally convex connected patches over supervoxels (Stein et al.,
//       CVPR 2014; convex_segmentation.h), which splits objects that touch, stand on each other
//       or lean on each other at the concave edges between them;
//     - kEuclidean: Euclidean clustering (Rusu 2009, PCL's EuclideanClusterExtraction), the
//       connected components of the graph joining points closer than cluster_tolerance;
//     keeping those with min_cluster_size to max_cluster_size points, largest first.
//
// Threading: SegmentTableTop is a pure function of its arguments; it may run on many threads.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "oe3d/io/point_cloud.h"
#include "oe3d/scene/convex_segmentation.h"

namespace oe3d::scene {

enum class Segmenter { kEuclidean, kConvex };

// "euclidean" or "convex"; ParseSegmenter throws InvalidArgument for any other name.
std::string SegmenterName(Segmenter segmenter);
Segmenter ParseSegmenter(std::string_view name);

// Defaults suit a Kinect-class sensor 0.5 to 1.5 m from a table.
struct SegmentationParams {
    // The up axis in the cloud's frame; zero = the camera's vertical, the sensor
    // orientation applied to (0, -1, 0) (image rows grow downwards).
    Eigen::Vector3f up = Eigen::Vector3f::Zero();
    float max_plane_angle_deg = 45.0f;  // largest angle between the plane's normal and up
    float plane_distance = 0.01f;       // metres; RANSAC inlier band (each side)
    int ransac_iterations = 1000;       // at most; fewer once ransac_confidence is reached
    double ransac_confidence = 0.999;   // probability of drawing three inliers of the plane
    int plane_sample_points = 20000;    // the plane is searched on a random sample this large
    float min_height = 0.006f;          // metres above the plane: object points start here
    float max_height = 0.5f;            // ... and end here
    Segmenter segmenter = Segmenter::kConvex;
    float cluster_tolerance = 0.02f;  // metres (kEuclidean)
    ConvexParams convex;              // kConvex
    int min_cluster_size = 300;       // points
    int max_cluster_size = 200000;    // points
    std::uint64_t seed = 1;

    // Throws InvalidArgument naming the parameter when a value cannot work.
    void Validate() const;
};

// n . x + d = 0 with |n| = 1 and n pointing away from the table toward the camera.
struct Plane {
    Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
    float d = 0.0f;

    float SignedDistance(const Eigen::Vector3f& point) const { return normal.dot(point) + d; }
};

// A pixel rectangle of an organized cloud, inclusive on both ends.
struct ImageBox {
    int col_min = 0;
    int row_min = 0;
    int col_max = 0;
    int row_max = 0;

    bool Contains(int col, int row) const {
        return col >= col_min && col <= col_max && row >= row_min && row <= row_max;
    }
};

struct SegmentedObject {
    std::vector<int> indices;  // into the scene cloud, ascending
    io::PointCloud cloud;      // the object's view: its points with every per-point field
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    Eigen::Vector3f min = Eigen::Vector3f::Zero();  // axis-aligned bounds in the cloud's frame
    Eigen::Vector3f max = Eigen::Vector3f::Zero();
    float height = 0.0f;          // highest point above the table, metres
    std::optional<ImageBox> box;  // organized scenes only
};

struct Segmentation {
    Plane plane;
    std::vector<int> table_indices;  // the plane's inliers in the scene, ascending
    // Dim: (hull vertices, 2) — the table's convex hull in plane coordinates (PlaneBasis),
    // counter-clockwise.
    std::vector<Eigen::Vector2f> hull;
    std::vector<SegmentedObject> objects;  // largest first
};

// Two unit vectors spanning the plane, (u, v, normal) right-handed: the plane coordinates of
// a point x are (u . x, v . x).
std::pair<Eigen::Vector3f, Eigen::Vector3f> PlaneBasis(const Plane& plane);

// The up axis params.up names for `cloud` (normalised).
Eigen::Vector3f UpAxis(const io::PointCloud& cloud, const SegmentationParams& params);

// Fits the dominant plane whose normal is within params.max_plane_angle_deg of the up axis.
// Throws InvalidInput when the scene has too few points or no such plane.
Plane FitTablePlane(const io::PointCloud& scene, const SegmentationParams& params);

// Connected components of the graph joining the points closer than `tolerance`, with
// min_size to max_size points each, largest first (ties: smallest first index); each
// component's indices ascending. Exact (every pair of points is decided by its distance).
std::vector<std::vector<int>> EuclideanClusters(const std::vector<Eigen::Vector3f>& points,
                                                float tolerance, int min_size, int max_size);

// Steps 1-3's result: the points of `scene` min_height to max_height above `plane` whose
// projection lies inside `hull` (plane coordinates, counter-clockwise), ascending.
std::vector<int> ObjectPoints(const io::PointCloud& scene, const Plane& plane,
                              const std::vector<Eigen::Vector2f>& hull,
                              const SegmentationParams& params);

// The whole pipeline. Throws InvalidArgument for bad params, InvalidInput for a scene with
// no table plane.
Segmentation SegmentTableTop(const io::PointCloud& scene, const SegmentationParams& params);

// The points of `cloud` at `indices`, with every per-point field; the result is unorganized.
io::PointCloud SelectPoints(const io::PointCloud& cloud, const std::vector<int>& indices);

}  // namespace oe3d::scene
