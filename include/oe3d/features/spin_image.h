// Spin images (A. E. Johnson and M. Hebert, "Using Spin Images for Efficient Object Recognition
// in Cluttered 3D Scenes", IEEE TPAMI 21(5), 1999) with the exact definition of PCL 1.13's
// pcl::SpinImageEstimation (rectangular, non-angular, rotation axis = the keypoint's normal),
// as used by the paper (Kasaei, IROS 2019, section III-A).
//
// For a keypoint p with normal n, every other point q of the whole cloud within the support
// length SL of p (the search radius) gives beta = (q - p) . n and alpha = |(q - p) x n|; bins
// are SL / IW / sqrt(2) wide, so the image covers the cylinder alpha < SL / sqrt(2),
// |beta| < SL / sqrt(2) that fits in the search sphere. The point is spread bilinearly over
// four bins of the (IW + 1) x (2 IW + 1) image (row = alpha bin, column = beta bin + IW), and
// the image is divided by its sum. Points coinciding with p are skipped; with
// support_angle_cos > 0, so are points whose normal makes |cos| < support_angle_cos with n.
//
// PCL's corner cases, kept: a NaN normal (fewer than 3 neighbours) makes the clamped cosine 1,
// so every point lands on alpha = 0 at beta = its distance; a NaN neighbour normal passes the
// support-angle test. One deliberate difference: where no point falls in the cylinder, PCL
// divides 0 by 0 (a NaN image); we leave the row all zeros.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <span>

#include "oe3d/core/types.h"
#include "oe3d/features/point_index.h"

namespace oe3d::features {

struct SpinImageParams {
    int image_width = 8;             // IW
    float support_length = 0.09f;    // SL, metres (PCL's search radius)
    float support_angle_cos = 0.0f;  // 0 = off

    int Bins() const { return (image_width + 1) * (2 * image_width + 1); }
};

// One spin image per keypoint. `normals` has one entry per point of `points`; only the
// keypoints' entries are read, plus those of their support points when support_angle_cos > 0.
// `index` must be built over `points`. Computed in parallel over keypoints with `threads`
// (0 = every core); the result does not depend on the thread count.
// Dim: (keypoints, Bins()), row-major, each row sums to 1 or is all zeros.
FeatureMatrix SpinImages(std::span<const Eigen::Vector3f> points,
                         std::span<const Eigen::Vector3f> normals, const PointIndex& index,
                         std::span<const std::uint32_t> keypoints, const SpinImageParams& params,
                         int threads);

}  // namespace oe3d::features
