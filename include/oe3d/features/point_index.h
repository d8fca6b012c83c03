// A kd-tree over a fixed set of 3D points for radius and nearest-neighbour queries (nanoflann,
// J. L. Blanco and P. K. Rai, 2014), with FLANN's conventions so that neighbourhoods match PCL's
// pcl::KdTreeFLANN: a point is within radius r when its float squared distance is strictly below
// float(r * r).
//
// Threading: const queries may run concurrently from any number of threads. The index keeps a
// view of the points, which must outlive it and not change.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace oe3d::features {

class PointIndex {
  public:
    explicit PointIndex(std::span<const Eigen::Vector3f> points);
    ~PointIndex();
    PointIndex(const PointIndex&) = delete;
    PointIndex& operator=(const PointIndex&) = delete;

    // Replaces `out` with the indices of the points within `radius` of `query`, in no particular
    // order (the query point itself included when it is one of the points).
    void RadiusSearch(const Eigen::Vector3f& query, double radius,
                      std::vector<std::uint32_t>& out) const;

    // The index of the point nearest to `query`; among points at exactly the same distance, the
    // smallest index. Precondition: the index is not empty.
    std::uint32_t Nearest(const Eigen::Vector3f& query) const;

    std::span<const Eigen::Vector3f> points() const { return points_; }
    std::size_t size() const { return points_.size(); }

  private:
    struct Tree;
    std::span<const Eigen::Vector3f> points_;
    std::unique_ptr<Tree> tree_;
};

}  // namespace oe3d::features
