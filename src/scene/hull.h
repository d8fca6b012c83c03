// 2-D convex hulls in plane coordinates (private to the scene module).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace oe3d::scene::internal {

// (a - o) x (b - o), in double: > 0 when o, a, b turn counter-clockwise. Inline: the hull and
// point-in-hull loops call it per point.
inline double Cross(const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return (static_cast<double>(a.x()) - o.x()) * (static_cast<double>(b.y()) - o.y()) -
           (static_cast<double>(a.y()) - o.y()) * (static_cast<double>(b.x()) - o.x());
}

// Andrew's monotone chain, counter-clockwise, without collinear vertices (fewer than 3
// distinct points: those points, sorted).
std::vector<Eigen::Vector2f> ConvexHull(std::vector<Eigen::Vector2f> points);

// True when p lies inside or on a counter-clockwise hull of at least 3 vertices.
bool InsideConvex(const std::vector<Eigen::Vector2f>& hull, const Eigen::Vector2f& p);

}  // namespace oe3d::scene::internal
