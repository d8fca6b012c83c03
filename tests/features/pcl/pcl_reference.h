// PCL 1.13's feature pipeline behind a plain interface (no Eigen, no PCL types), for the PCL
// oracle test and benchmark. pcl_reference.cpp is compiled for the baseline x86-64 like
// Debian's PCL libraries: compiling PCL's headers with -march=native changes Eigen's alignment
// and crashes inside PCL, so no Eigen object may cross between that file and ours.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace oe3d::features::pcl_reference {

class Reference {
  public:
    // Loads with pcl::io::loadPCDFile and removes the NaN points (as io::LoadCloud drops them).
    explicit Reference(const std::string& path);
    ~Reference();
    Reference(const Reference&) = delete;
    Reference& operator=(const Reference&) = delete;

    std::size_t size() const;
    // x y z per point.
    std::vector<float> Points() const;
    std::array<float, 3> SensorOrigin() const;
    // NormalEstimation (NormalEstimationOMP for threads > 1) at every point: x y z per point.
    std::vector<float> Normals(double radius, int threads) const;

    struct Keypoints {
        std::vector<std::uint32_t> indices;  // nearest cloud point (KdTreeFLANN) per centroid
        std::vector<float> centroids;        // x y z per VoxelGrid output point
    };
    Keypoints VoxelKeypoints(float leaf) const;

    // SpinImageEstimation<PointXYZ, Normal, Histogram<153>> (IW 8) over the whole cloud, at
    // `keypoints`, with these normals (x y z per point): 153 bins per keypoint.
    std::vector<float> SpinImages(const std::vector<float>& normals,
                                  const std::vector<std::uint32_t>& keypoints, float support,
                                  float support_angle_cos) const;

    // The whole reference pipeline (VoxelGrid + nearest, normals at every point, spin images
    // at the keypoints given as indices into the full cloud); returns the number of images.
    std::size_t Pipeline(float leaf, double normal_radius, float support, int threads) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace oe3d::features::pcl_reference
