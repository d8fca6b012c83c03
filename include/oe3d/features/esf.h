// The Ensemble of Shape Functions (W. Wohlkinger and M. Vincze, "Ensemble of Shape Functions
// for 3D Object Classification", ROBIO 2011): a global shape descriptor of one object view,
// added beside the paper's spin images (issue 12).
//
// 640 bins = 10 histograms of 64, in PCL 1.13 pcl::ESFEstimation's output order, so that our
// vectors line up with PCL's bin for bin:
//   bins   0-191  A3 (the triplet's angle) in / out / mixed,
//   bins 192-383  D3 (the triplet's area) in / out / mixed,
//   bins 384-575  D2 (point-pair distance) of pairs whose line lies inside / outside / across
//                 the view's voxel occupancy,
//   bins 576-639  the D2 ratio (the fraction of the line inside),
// over a grid x grid x grid occupancy grid fitted to the view, from `samples` random point
// triplets. The whole histogram sums to 1. docs/features.md lists every point where we differ
// from PCL and why.
//
// Seeded: the same points, params and seed give the same bins, bit for bit, on any thread
// count (PCL seeds from the clock).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <span>

#include "oe3d/core/types.h"
#include "oe3d/io/point_cloud.h"

namespace oe3d::features {

inline constexpr int kEsfHistograms = 10;
inline constexpr int kEsfBinsPerHistogram = 64;
inline constexpr int kEsfBins = kEsfHistograms * kEsfBinsPerHistogram;  // 640

struct EsfParams {
    int samples = 20000;     // point triplets (PCL: 20,000)
    int grid = 64;           // occupancy voxels per side (PCL: 64)
    std::uint64_t seed = 1;  // seeds the triplet sampling

    // Throws InvalidArgument naming the parameter when a value cannot work.
    void Validate() const;
};

// Dim: (kEsfBins), summing to 1. Throws InvalidInput when the points cannot describe a shape
// (fewer than 3 distinct points, or every point in one voxel), never NaN bins.
Vector Esf(std::span<const Eigen::Vector3f> points, const EsfParams& params);
Vector Esf(const io::PointCloud& cloud, const EsfParams& params);

}  // namespace oe3d::features
