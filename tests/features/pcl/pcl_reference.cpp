#include "pcl_reference.h"

#include <pcl/features/normal_3d.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/spin_image.h>
#include <pcl/filters/filter.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <stdexcept>

namespace oe3d::features::pcl_reference {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;
using SpinHistogram = pcl::Histogram<153>;

struct Reference::Impl {
    Cloud::Ptr cloud = std::make_shared<Cloud>();
};

Reference::Reference(const std::string& path) : impl_(std::make_unique<Impl>()) {
    if (pcl::io::loadPCDFile(path, *impl_->cloud) != 0) {
        throw std::runtime_error(path + ": PCL cannot load it");
    }
    pcl::Indices kept;
    pcl::removeNaNFromPointCloud(*impl_->cloud, *impl_->cloud, kept);
}

Reference::~Reference() = default;

std::size_t Reference::size() const { return impl_->cloud->size(); }

std::vector<float> Reference::Points() const {
    std::vector<float> xyz;
    for (const auto& p : *impl_->cloud) xyz.insert(xyz.end(), {p.x, p.y, p.z});
    return xyz;
}

std::array<float, 3> Reference::SensorOrigin() const {
    const auto& origin = impl_->cloud->sensor_origin_;
    return {origin[0], origin[1], origin[2]};
}

namespace {

Normals::Ptr ComputeNormals(const Cloud::Ptr& cloud, double radius, int threads) {
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    auto normals = std::make_shared<Normals>();
    if (threads > 1) {
        pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation(
            static_cast<unsigned int>(threads));
        estimation.setInputCloud(cloud);
        estimation.setSearchMethod(tree);
        estimation.setRadiusSearch(radius);
        estimation.compute(*normals);
    } else {
        pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
        estimation.setInputCloud(cloud);
        estimation.setSearchMethod(tree);
        estimation.setRadiusSearch(radius);
        estimation.compute(*normals);
    }
    return normals;
}

Reference::Keypoints ComputeKeypoints(const Cloud::Ptr& cloud, float leaf) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    grid.setLeafSize(leaf, leaf, leaf);
    Cloud centroids;
    grid.filter(centroids);
    pcl::KdTreeFLANN<pcl::PointXYZ> flann;
    flann.setInputCloud(cloud);
    Reference::Keypoints keypoints;
    pcl::Indices nearest(1);
    std::vector<float> distances(1);
    for (const auto& c : centroids) {
        if (flann.nearestKSearch(c, 1, nearest, distances) != 1) {
            throw std::runtime_error("KdTreeFLANN found no nearest point");
        }
        keypoints.indices.push_back(static_cast<std::uint32_t>(nearest[0]));
        keypoints.centroids.insert(keypoints.centroids.end(), {c.x, c.y, c.z});
    }
    return keypoints;
}

std::vector<float> ComputeSpinImages(const Cloud::Ptr& cloud, const Normals::Ptr& normals,
                                     const std::vector<std::uint32_t>& keypoints, float support,
                                     float support_angle_cos) {
    pcl::SpinImageEstimation<pcl::PointXYZ, pcl::Normal, SpinHistogram> spin(8, support_angle_cos,
                                                                             0);
    spin.setInputCloud(cloud);
    spin.setIndices(std::make_shared<pcl::Indices>(keypoints.begin(), keypoints.end()));
    spin.setInputNormals(normals);
    spin.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
    spin.setRadiusSearch(support);
    pcl::PointCloud<SpinHistogram> images;
    spin.compute(images);
    std::vector<float> bins;
    for (const auto& image : images)
        bins.insert(bins.end(), image.histogram, image.histogram + 153);
    return bins;
}

}  // namespace

std::vector<float> Reference::Normals(double radius, int threads) const {
    const auto normals = ComputeNormals(impl_->cloud, radius, threads);
    std::vector<float> xyz;
    for (const auto& n : *normals) xyz.insert(xyz.end(), {n.normal_x, n.normal_y, n.normal_z});
    return xyz;
}

Reference::Keypoints Reference::VoxelKeypoints(float leaf) const {
    return ComputeKeypoints(impl_->cloud, leaf);
}

std::vector<float> Reference::SpinImages(const std::vector<float>& normals,
                                         const std::vector<std::uint32_t>& keypoints, float support,
                                         float support_angle_cos) const {
    auto cloud_normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
    for (std::size_t i = 0; i + 2 < normals.size(); i += 3) {
        cloud_normals->push_back(pcl::Normal(normals[i], normals[i + 1], normals[i + 2]));
    }
    return ComputeSpinImages(impl_->cloud, cloud_normals, keypoints, support, support_angle_cos);
}

std::size_t Reference::Pipeline(float leaf, double normal_radius, float support,
                                int threads) const {
    const Keypoints keypoints = ComputeKeypoints(impl_->cloud, leaf);
    const auto normals = ComputeNormals(impl_->cloud, normal_radius, threads);
    return ComputeSpinImages(impl_->cloud, normals, keypoints.indices, support, 0.0f).size() / 153;
}

}  // namespace oe3d::features::pcl_reference
