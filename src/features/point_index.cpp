#include "oe3d/features/point_index.h"

#include <nanoflann.hpp>

#include <cmath>
#include <limits>

namespace oe3d::features {
namespace {

// nanoflann's dataset interface over the span of points.
struct Cloud {
    std::span<const Eigen::Vector3f> points;

    std::size_t kdtree_get_point_count() const { return points.size(); }
    float kdtree_get_pt(std::uint32_t i, std::size_t dim) const {
        return points[i][static_cast<Eigen::Index>(dim)];
    }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
        return false;
    }
};

// Collects indices only (no distances, no sorting): FLANN's strict `dist < radius` test.
class RadiusCollector {
  public:
    RadiusCollector(float radius_sq, std::vector<std::uint32_t>& out)
        : radius_sq_(radius_sq), out_(out) {}
    bool full() const { return true; }
    float worstDist() const { return radius_sq_; }
    bool addPoint(float dist, std::uint32_t index) {
        if (dist < radius_sq_) out_.push_back(index);
        return true;
    }
    std::size_t size() const { return out_.size(); }

  private:
    float radius_sq_;
    std::vector<std::uint32_t>& out_;
};

// The single nearest point; exact ties go to the smallest index. worstDist() is one ulp above
// the best distance so that nanoflann (which tests `dist < worstDist()`) still offers ties.
class NearestCollector {
  public:
    bool full() const { return found_; }
    float worstDist() const {
        return found_ ? std::nextafter(best_, std::numeric_limits<float>::infinity())
                      : std::numeric_limits<float>::infinity();
    }
    bool addPoint(float dist, std::uint32_t index) {
        if (!found_ || dist < best_ || (dist == best_ && index < index_)) {
            best_ = dist;
            index_ = index;
            found_ = true;
        }
        return true;
    }
    std::uint32_t index() const { return index_; }

  private:
    float best_ = std::numeric_limits<float>::infinity();
    std::uint32_t index_ = 0;
    bool found_ = false;
};

using Tree3 = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud, float>,
                                                  Cloud, 3, std::uint32_t>;

}  // namespace

struct PointIndex::Tree {
    explicit Tree(std::span<const Eigen::Vector3f> points)
        : cloud{points},
          tree(3, cloud,
               nanoflann::KDTreeSingleIndexAdaptorParams(
                   16, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)) {
        // nanoflann cannot build over zero points; an empty index answers every query empty.
        if (!points.empty()) tree.buildIndex();
    }
    Cloud cloud;
    Tree3 tree;
};

PointIndex::PointIndex(std::span<const Eigen::Vector3f> points)
    : points_(points), tree_(std::make_unique<Tree>(points)) {}

PointIndex::~PointIndex() = default;

void PointIndex::RadiusSearch(const Eigen::Vector3f& query, double radius,
                              std::vector<std::uint32_t>& out) const {
    out.clear();
    if (points_.empty()) return;
    RadiusCollector collector(static_cast<float>(radius * radius), out);
    tree_->tree.findNeighbors(collector, query.data(), nanoflann::SearchParams(32, 0.0f, false));
}

std::uint32_t PointIndex::Nearest(const Eigen::Vector3f& query) const {
    NearestCollector collector;
    tree_->tree.findNeighbors(collector, query.data(), nanoflann::SearchParams());
    return collector.index();
}

}  // namespace oe3d::features
