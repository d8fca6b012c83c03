// PCL 1.13's pcl::ESFEstimation behind a plain interface (no Eigen, no PCL types), for the ESF
// oracle test and benchmark; compiled for the baseline x86-64 like pcl_reference.cpp (see
// there for why no Eigen object may cross).
#pragma once

#include <memory>
#include <vector>

namespace oe3d::features::pcl_reference {

class PclEsf {
  public:
    // x y z per point, in this order (PCL's samples are indices into it).
    explicit PclEsf(const std::vector<float>& xyz);
    ~PclEsf();
    PclEsf(const PclEsf&) = delete;
    PclEsf& operator=(const PclEsf&) = delete;

    // ESFEstimation<PointXYZ, ESFSignature640>::compute: 640 bins. PCL seeds rand() from
    // time(nullptr) on every call and always draws 20,000 triplets, so two calls within one
    // second on the same point order return the same bins.
    std::vector<float> Compute() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace oe3d::features::pcl_reference
