#include "oe3d/features/point_index.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <array>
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

// nanoflann's tree, flattened for radius searches: its nodes in an array and the points in
// the tree's order (its vAcc permutation), by coordinate, so that a leaf's distances are one
// vectorised loop. RadiusSearch walks it exactly as nanoflann's searchLevel does (the same
// child first, the same float distances and pruning tests), so it returns the same points in
// the same order, which the spin images' sums depend on.
struct FlatNode {
    float divlow = 0.0f;
    float divhigh = 0.0f;
    std::uint32_t first = 0;  // leaf: points [first, last); inner: children first, last
    std::uint32_t last = 0;
    int divfeat = -1;  // -1 for a leaf
    // A leaf's bounding box (low x, y, z, then high x, y, z).
    std::array<float, 6> box{};
};

struct PointIndex::Tree {
    explicit Tree(std::span<const Eigen::Vector3f> points)
        : cloud{points},
          tree(3, cloud,
               nanoflann::KDTreeSingleIndexAdaptorParams(
                   16, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)) {
        // nanoflann cannot build over zero points; an empty index answers every query empty.
        if (points.empty()) return;
        tree.buildIndex();
        order.assign(tree.vAcc.begin(), tree.vAcc.end());
        for (int axis = 0; axis < 3; ++axis) {
            coordinates[axis].resize(order.size());
            for (std::size_t i = 0; i < order.size(); ++i) {
                coordinates[axis][i] = points[order[i]][axis];
            }
            low[axis] = tree.root_bbox[axis].low;
            high[axis] = tree.root_bbox[axis].high;
        }
        Flatten(tree.root_node);
    }

    std::uint32_t Flatten(const Tree3::Node* node) {
        const auto at = static_cast<std::uint32_t>(nodes.size());
        nodes.emplace_back();
        if (node->child1 == nullptr && node->child2 == nullptr) {
            nodes[at].first = static_cast<std::uint32_t>(node->node_type.lr.left);
            nodes[at].last = static_cast<std::uint32_t>(node->node_type.lr.right);
            auto& box = nodes[at].box;
            for (int axis = 0; axis < 3; ++axis) {
                box[axis] = std::numeric_limits<float>::infinity();
                box[axis + 3] = -std::numeric_limits<float>::infinity();
                for (std::uint32_t i = nodes[at].first; i < nodes[at].last; ++i) {
                    box[axis] = std::min(box[axis], coordinates[axis][i]);
                    box[axis + 3] = std::max(box[axis + 3], coordinates[axis][i]);
                }
            }
            return at;
        }
        nodes[at].divfeat = static_cast<int>(node->node_type.sub.divfeat);
        nodes[at].divlow = node->node_type.sub.divlow;
        nodes[at].divhigh = node->node_type.sub.divhigh;
        const std::uint32_t child1 = Flatten(node->child1);
        const std::uint32_t child2 = Flatten(node->child2);
        nodes[at].first = child1;
        nodes[at].last = child2;
        return at;
    }

    // nanoflann's searchLevel for a radius set (worstDist() = radius_sq, epsError 1).
    void Search(const float* query, std::uint32_t at, float mindistsq, float* dists,
                float radius_sq, std::uint32_t* out, std::size_t& count) const {
        const FlatNode& node = nodes[at];
        if (node.divfeat < 0) {
            const float* __restrict x = coordinates[0].data();
            const float* __restrict y = coordinates[1].data();
            const float* __restrict z = coordinates[2].data();
            const float qx = query[0], qy = query[1], qz = query[2];
            // The box's farthest corner, its distance computed as a point's would be: rounding
            // is monotonic, so no point of the box computes farther. Inside the radius, every
            // point of the leaf is, without testing them one by one.
            const float m0 = std::max(std::abs(qx - node.box[0]), std::abs(qx - node.box[3]));
            const float m1 = std::max(std::abs(qy - node.box[1]), std::abs(qy - node.box[4]));
            const float m2 = std::max(std::abs(qz - node.box[2]), std::abs(qz - node.box[5]));
            float farthest = m0 * m0;
            farthest += m1 * m1;
            farthest += m2 * m2;
            if (farthest < radius_sq) {
                std::copy(order.begin() + node.first, order.begin() + node.last, out + count);
                count += node.last - node.first;
                return;
            }
            for (std::uint32_t i = node.first; i < node.last; ++i) {
                // L2_Simple_Adaptor::evalMetric: 0 + d0^2 + d1^2 + d2^2, in this order.
                const float d0 = qx - x[i];
                const float d1 = qy - y[i];
                const float d2 = qz - z[i];
                float dist = d0 * d0;
                dist += d1 * d1;
                dist += d2 * d2;
                out[count] = order[i];
                count += dist < radius_sq ? 1 : 0;
            }
            return;
        }
        const int idx = node.divfeat;
        const float val = query[idx];
        const float diff1 = val - node.divlow;
        const float diff2 = val - node.divhigh;
        std::uint32_t best = node.first;
        std::uint32_t other = node.last;
        float cut_dist = diff2 * diff2;  // accum_dist(val, divhigh)
        if (!((diff1 + diff2) < 0)) {
            best = node.last;
            other = node.first;
            cut_dist = diff1 * diff1;  // accum_dist(val, divlow)
        }
        Search(query, best, mindistsq, dists, radius_sq, out, count);
        const float dst = dists[idx];
        mindistsq = mindistsq + cut_dist - dst;
        dists[idx] = cut_dist;
        if (mindistsq <= radius_sq) Search(query, other, mindistsq, dists, radius_sq, out, count);
        dists[idx] = dst;
    }

    Cloud cloud;
    Tree3 tree;
    std::vector<FlatNode> nodes;
    std::vector<std::uint32_t> order;
    std::array<std::vector<float>, 3> coordinates;
    std::array<float, 3> low{};  // the root's bounding box
    std::array<float, 3> high{};
};

PointIndex::PointIndex(std::span<const Eigen::Vector3f> points)
    : points_(points), tree_(std::make_unique<Tree>(points)) {}

PointIndex::~PointIndex() = default;

void PointIndex::RadiusSearch(const Eigen::Vector3f& query, double radius,
                              std::vector<std::uint32_t>& out) const {
    out.clear();
    if (points_.empty()) return;
    const auto radius_sq = static_cast<float>(radius * radius);
    // nanoflann's findNeighbors: the initial distances to the root's box, then the root.
    float dists[3] = {0.0f, 0.0f, 0.0f};
    float distsq = 0.0f;
    for (int i = 0; i < 3; ++i) {
        if (query[i] < tree_->low[i]) {
            dists[i] = (query[i] - tree_->low[i]) * (query[i] - tree_->low[i]);
            distsq += dists[i];
        }
        if (query[i] > tree_->high[i]) {
            dists[i] = (query[i] - tree_->high[i]) * (query[i] - tree_->high[i]);
            distsq += dists[i];
        }
    }
    out.resize(points_.size());  // room for every point; cut to the count found
    std::size_t count = 0;
    tree_->Search(query.data(), 0, distsq, dists, radius_sq, out.data(), count);
    out.resize(count);
}

std::uint32_t PointIndex::Nearest(const Eigen::Vector3f& query) const {
    NearestCollector collector;
    tree_->tree.findNeighbors(collector, query.data(), nanoflann::SearchParams());
    return collector.index();
}

}  // namespace oe3d::features
