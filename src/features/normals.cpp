#include "oe3d/features/normals.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "oe3d/core/parallel.h"

namespace oe3d::features {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The roots of the characteristic cubic of the symmetric matrix m, ascending (PCL's
// computeRoots: the trigonometric solution, falling back to the quadratic when a root is 0).
Eigen::Vector3d SymmetricRoots(const Eigen::Matrix3d& m) {
    const auto quadratic = [](double b, double c) {
        const double d = std::max(0.0, b * b - 4.0 * c);
        const double sd = std::sqrt(d);
        return Eigen::Vector3d(0.0, 0.5 * (b - sd), 0.5 * (b + sd));
    };
    const double c0 = m(0, 0) * m(1, 1) * m(2, 2) + 2.0 * m(0, 1) * m(0, 2) * m(1, 2) -
                      m(0, 0) * m(1, 2) * m(1, 2) - m(1, 1) * m(0, 2) * m(0, 2) -
                      m(2, 2) * m(0, 1) * m(0, 1);
    const double c1 = m(0, 0) * m(1, 1) - m(0, 1) * m(0, 1) + m(0, 0) * m(2, 2) -
                      m(0, 2) * m(0, 2) + m(1, 1) * m(2, 2) - m(1, 2) * m(1, 2);
    const double c2 = m(0, 0) + m(1, 1) + m(2, 2);
    if (std::abs(c0) < std::numeric_limits<double>::epsilon()) return quadratic(c2, c1);

    const double c2_over_3 = c2 / 3.0;
    const double a_over_3 = std::min(0.0, (c1 - c2 * c2_over_3) / 3.0);
    const double half_b = 0.5 * (c0 + c2_over_3 * (2.0 * c2_over_3 * c2_over_3 - c1));
    const double q = std::min(0.0, half_b * half_b + a_over_3 * a_over_3 * a_over_3);
    const double rho = std::sqrt(-a_over_3);
    const double theta = std::atan2(std::sqrt(-q), half_b) / 3.0;
    const double cos_theta = std::cos(theta);
    const double sin_theta = std::sin(theta);
    const double sqrt3 = std::sqrt(3.0);
    Eigen::Vector3d roots(c2_over_3 + 2.0 * rho * cos_theta,
                          c2_over_3 - rho * (cos_theta + sqrt3 * sin_theta),
                          c2_over_3 - rho * (cos_theta - sqrt3 * sin_theta));
    std::sort(roots.data(), roots.data() + 3);
    if (roots(0) <= 0.0) return quadratic(c2, c1);
    return roots;
}

}  // namespace

Eigen::Vector3f PlaneNormal(std::span<const Eigen::Vector3f> points,
                            std::span<const std::uint32_t> neighbours) {
    if (neighbours.size() < 3) return Eigen::Vector3f::Constant(kNaN);
    // Covariance of the neighbours, shifted by the first one for accuracy. The sums of d and
    // of d d^T in neighbour order, the 6 distinct products only (d_i d_j == d_j d_i exactly).
    const Eigen::Vector3d shift = points[neighbours[0]].cast<double>();
    const double shift_x = shift.x(), shift_y = shift.y(), shift_z = shift.z();
    double sx = 0.0, sy = 0.0, sz = 0.0;
    double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
    for (const std::uint32_t n : neighbours) {
        const Eigen::Vector3f& p = points[n];
        const double dx = static_cast<double>(p.x()) - shift_x;
        const double dy = static_cast<double>(p.y()) - shift_y;
        const double dz = static_cast<double>(p.z()) - shift_z;
        sx += dx;
        sy += dy;
        sz += dz;
        xx += dx * dx;
        xy += dx * dy;
        xz += dx * dz;
        yy += dy * dy;
        yz += dy * dz;
        zz += dz * dz;
    }
    const Eigen::Vector3d sum(sx, sy, sz);
    Eigen::Matrix3d products;
    products << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    const double count = static_cast<double>(neighbours.size());
    const Eigen::Vector3d mean = sum / count;
    const Eigen::Matrix3d covariance = products / count - mean * mean.transpose();

    // Smallest eigenvector, PCL's eigen33 in double.
    double scale = covariance.cwiseAbs().maxCoeff();
    if (scale <= std::numeric_limits<double>::min()) scale = 1.0;
    Eigen::Matrix3d scaled = covariance / scale;
    const Eigen::Vector3d roots = SymmetricRoots(scaled);
    scaled.diagonal().array() -= roots(0);
    const Eigen::Vector3d crosses[3] = {scaled.row(0).cross(scaled.row(1)),
                                        scaled.row(0).cross(scaled.row(2)),
                                        scaled.row(1).cross(scaled.row(2))};
    int best = 0;
    double best_norm = crosses[0].norm();
    for (int i = 1; i < 3; ++i) {
        const double norm = crosses[i].norm();
        if (norm > best_norm) {
            best = i;
            best_norm = norm;
        }
    }
    // All points coincide: 0 / 0 gives NaN, as in PCL.
    return (crosses[best] / best_norm).cast<float>();
}

Eigen::Vector3f FlipTowardViewpoint(const Eigen::Vector3f& normal, const Eigen::Vector3f& point,
                                    const Eigen::Vector3f& viewpoint) {
    const Eigen::Vector3f to_viewpoint = viewpoint - point;
    const float cos_theta = to_viewpoint.x() * normal.x() + to_viewpoint.y() * normal.y() +
                            to_viewpoint.z() * normal.z();
    return cos_theta < 0.0f ? Eigen::Vector3f(-normal) : normal;
}

std::vector<Eigen::Vector3f> EstimateNormals(std::span<const Eigen::Vector3f> points,
                                             const PointIndex& index,
                                             std::span<const std::uint32_t> at, double radius,
                                             const Eigen::Vector3f& viewpoint, int threads) {
    std::vector<Eigen::Vector3f> normals(at.size());
    const int workers = ResolveThreads(threads);
    // One neighbour buffer per chunk of `at`, so the work is split by chunk, not by point.
    const std::size_t chunks = std::min<std::size_t>(at.size(), static_cast<std::size_t>(workers));
    ParallelFor(chunks, workers, [&](std::size_t chunk) {
        std::vector<std::uint32_t> neighbours;
        const std::size_t begin = at.size() * chunk / chunks;
        const std::size_t end = at.size() * (chunk + 1) / chunks;
        for (std::size_t i = begin; i < end; ++i) {
            const Eigen::Vector3f& p = points[at[i]];
            index.RadiusSearch(p, radius, neighbours);
            normals[i] = FlipTowardViewpoint(PlaneNormal(points, neighbours), p, viewpoint);
        }
    });
    return normals;
}

}  // namespace oe3d::features
