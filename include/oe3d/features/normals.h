// Surface normals by principal component analysis of a radius neighbourhood, as
// pcl::NormalEstimation (R. B. Rusu, "Semantic 3D Object Maps for Everyday Manipulation in Human
// Living Environments", PhD thesis, 2009): the eigenvector of the smallest eigenvalue of the
// neighbours' covariance, flipped toward the viewpoint.
//
// PCL computes in float; we accumulate the covariance and solve the 3x3 eigenproblem in double
// with PCL's closed-form method (scaled characteristic cubic, then the largest cross product of
// two rows of the shifted matrix), so normals agree with PCL's to its float rounding and are
// more accurate where the neighbourhood is nearly degenerate. Like PCL, a neighbourhood of fewer
// than 3 points (the query point counts) gives a NaN normal, and so does one whose points all
// coincide.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <vector>

#include "oe3d/features/point_index.h"

namespace oe3d::features {

// The unit normal of the least-squares plane through points[neighbours], unoriented (sign as
// the eigen solver leaves it); NaN for fewer than 3 neighbours or a degenerate neighbourhood.
Eigen::Vector3f PlaneNormal(std::span<const Eigen::Vector3f> points,
                            std::span<const std::uint32_t> neighbours);

// Flips `normal` so that it points toward `viewpoint` from `point` (PCL's
// flipNormalTowardsViewpoint: flipped when (viewpoint - point) . normal < 0, in float).
Eigen::Vector3f FlipTowardViewpoint(const Eigen::Vector3f& normal, const Eigen::Vector3f& point,
                                    const Eigen::Vector3f& viewpoint);

// The normal at points[at[i]] for each i, over the neighbours within `radius` in the whole
// cloud, flipped toward `viewpoint` (PCL's default viewpoint is the cloud's sensor origin).
// Computed in parallel over `at` with `threads` (0 = every core); the result does not depend on
// the thread count. `index` must be built over `points`.
std::vector<Eigen::Vector3f> EstimateNormals(std::span<const Eigen::Vector3f> points,
                                             const PointIndex& index,
                                             std::span<const std::uint32_t> at, double radius,
                                             const Eigen::Vector3f& viewpoint, int threads);

}  // namespace oe3d::features
