#include "pcl_esf_reference.h"

#include <pcl/features/esf.h>
#include <pcl/point_types.h>

#include <stdexcept>

namespace oe3d::features::pcl_reference {

struct PclEsf::Impl {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    // Built once: its constructor allocates PCL's 64^3 lookup table, which compute() reuses.
    mutable pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> estimation;
};

PclEsf::PclEsf(const std::vector<float>& xyz) : impl_(std::make_unique<Impl>()) {
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
        impl_->cloud->push_back(pcl::PointXYZ(xyz[i], xyz[i + 1], xyz[i + 2]));
    }
    impl_->estimation.setInputCloud(impl_->cloud);
}

PclEsf::~PclEsf() = default;

std::vector<float> PclEsf::Compute() const {
    pcl::PointCloud<pcl::ESFSignature640> signature;
    impl_->estimation.compute(signature);
    if (signature.size() != 1) throw std::runtime_error("ESFEstimation returned no signature");
    return {signature[0].histogram, signature[0].histogram + 640};
}

}  // namespace oe3d::features::pcl_reference
