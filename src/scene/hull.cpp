// The 2-D convex hull both segmenters use (the table's, and a segment's footprint).
#include "hull.h"

#include <algorithm>

namespace oe3d::scene::internal {

// Andrew's monotone chain, counter-clockwise, without collinear vertices. The Akl-Toussaint
// heuristic first drops the points strictly inside the octagon of extreme points, which
// leaves the hull unchanged.
std::vector<Eigen::Vector2f> ConvexHull(std::vector<Eigen::Vector2f> points) {
    if (points.size() >= 16) {
        const auto extreme = [&](auto key) {
            return *std::max_element(points.begin(), points.end(),
                                     [&](const auto& a, const auto& b) { return key(a) < key(b); });
        };
        std::vector<Eigen::Vector2f> octagon = {
            extreme([](const Eigen::Vector2f& p) { return p.x(); }),
            extreme([](const Eigen::Vector2f& p) { return p.x() + p.y(); }),
            extreme([](const Eigen::Vector2f& p) { return p.y(); }),
            extreme([](const Eigen::Vector2f& p) { return p.y() - p.x(); }),
            extreme([](const Eigen::Vector2f& p) { return -p.x(); }),
            extreme([](const Eigen::Vector2f& p) { return -p.x() - p.y(); }),
            extreme([](const Eigen::Vector2f& p) { return -p.y(); }),
            extreme([](const Eigen::Vector2f& p) { return p.x() - p.y(); }),
        };
        octagon.erase(std::unique(octagon.begin(), octagon.end()), octagon.end());
        while (octagon.size() > 1 && octagon.front() == octagon.back()) octagon.pop_back();
        if (octagon.size() >= 3) {
            std::erase_if(points, [&](const Eigen::Vector2f& p) {
                for (std::size_t k = 0; k < octagon.size(); ++k) {
                    if (Cross(octagon[k], octagon[(k + 1) % octagon.size()], p) <= 0.0) {
                        return false;
                    }
                }
                return true;
            });
        }
    }
    std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) {
        return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
    });
    points.erase(std::unique(points.begin(), points.end()), points.end());
    if (points.size() < 3) return points;
    std::vector<Eigen::Vector2f> hull(2 * points.size());
    std::size_t k = 0;
    for (const auto& p : points) {
        while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
        hull[k++] = p;
    }
    for (std::size_t i = points.size() - 1, lower = k + 1; i > 0; --i) {
        const auto& p = points[i - 1];
        while (k >= lower && Cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
        hull[k++] = p;
    }
    hull.resize(k - 1);
    return hull;
}

bool InsideConvex(const std::vector<Eigen::Vector2f>& hull, const Eigen::Vector2f& p) {
    if (hull.size() < 3) return false;
    for (std::size_t k = 0; k < hull.size(); ++k) {
        if (Cross(hull[k], hull[(k + 1) % hull.size()], p) < 0.0) return false;
    }
    return true;
}

}  // namespace oe3d::scene::internal
