// Keypoints on a voxel grid (Kasaei, IROS 2019, section III-A): the cloud is voxelized with
// pcl::VoxelGrid's exact semantics and one cloud point is kept per occupied voxel.
//
// Voxel grid (as pcl::VoxelGrid): with inv = 1.0f / voxel_size (float), a point p falls in cell
// floor(p * inv) (float product, per axis); cells are numbered from floor(min_p * inv) of the
// cloud's bounding box and visited in PCL's output order (x fastest, then y, then z). PCL gives
// up and returns the whole cloud when the grid would have more than 2^31 cells; we do not need
// to and never do.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <vector>

#include "oe3d/features/point_index.h"

namespace oe3d::features {

enum class KeypointMode {
    kNearestToCentroid,  // per occupied voxel, the cloud point nearest the voxel's centroid
                         // (the authors' reference code; the default)
    kNearestToCentre,    // per occupied voxel, the cloud point nearest the voxel's centre
                         // (what the paper's text describes)
};

// One keypoint per occupied voxel, as an index into `points`, in PCL's voxel order. The nearest
// point is searched over the whole cloud (as the reference code's kd-tree search after
// VoxelGrid), so two voxels may yield the same point; both are kept. Ties go to the smallest
// index. `index` must be built over `points`. Precondition: voxel_size > 0 (FeatureParams
// validates it).
std::vector<std::uint32_t> VoxelKeypoints(std::span<const Eigen::Vector3f> points,
                                          const PointIndex& index, float voxel_size,
                                          KeypointMode mode);

}  // namespace oe3d::features
