// The 2-D convex hull both segmenters use (the table's, and a segment's footprint).
#include "hull.h"

#include <algorithm>
#include <array>

namespace oe3d::scene::internal {

// Andrew's monotone chain, counter-clockwise, without collinear vertices. The Akl-Toussaint
// heuristic first drops the points strictly inside the octagon of extreme points, which
// leaves the hull unchanged.
std::vector<Eigen::Vector2f> ConvexHull(std::vector<Eigen::Vector2f> points) {
    if (points.size() >= 16) {
        // The first point of greatest key in each of eight directions (std::max_element's
        // choice), all in one pass.
        const auto keys = [](const Eigen::Vector2f& p) {
            return std::array<float, 8>{p.x(),  p.x() + p.y(),  p.y(),  p.y() - p.x(),
                                        -p.x(), -p.x() - p.y(), -p.y(), p.x() - p.y()};
        };
        std::array<float, 8> best = keys(points.front());
        std::array<std::size_t, 8> at{};
        for (std::size_t i = 1; i < points.size(); ++i) {
            const std::array<float, 8> key = keys(points[i]);
            for (std::size_t d = 0; d < 8; ++d) {
                if (best[d] < key[d]) {
                    best[d] = key[d];
                    at[d] = i;
                }
            }
        }
        std::vector<Eigen::Vector2f> octagon;
        for (const std::size_t i : at) octagon.push_back(points[i]);
        octagon.erase(std::unique(octagon.begin(), octagon.end()), octagon.end());
        while (octagon.size() > 1 && octagon.front() == octagon.back()) octagon.pop_back();
        if (octagon.size() >= 3) {
            std::erase_if(points, [&](const Eigen::Vector2f& p) {
                for (std::size_t k = 0, j = octagon.size() - 1; k < octagon.size(); j = k++) {
                    if (Cross(octagon[j], octagon[k], p) <= 0.0) return false;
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
    // Edge (j, k) for every k, the closing edge first: no division per edge.
    for (std::size_t k = 0, j = hull.size() - 1; k < hull.size(); j = k++) {
        if (Cross(hull[j], hull[k], p) < 0.0) return false;
    }
    return true;
}

}  // namespace oe3d::scene::internal
