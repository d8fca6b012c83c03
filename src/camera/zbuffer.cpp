#include "zbuffer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace oe3d::camera::detail {
namespace {

// Triangles are clipped this close in front of the camera (metres); every return is much
// farther (NoiseParams::min_depth), this only keeps projections finite.
constexpr double kNearPlane = 1e-3;
// Pixels beyond each side of the image where triangles are clipped: far enough that clipping
// never shows, near enough that edge functions of 1/256-pixel coordinates (about 2^22) stay
// far inside int64.
constexpr double kGuardBand = 8192.0;

std::int64_t FloorDiv(std::int64_t a, std::int64_t b) {
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}
std::int64_t CeilDiv(std::int64_t a, std::int64_t b) { return -FloorDiv(-a, b); }

// Twice the signed area of (a, b, p): positive when p is to the inside of the edge a -> b of a
// positively oriented triangle.
std::int64_t EdgeValue(const FixedPoint& a, const FixedPoint& b, const FixedPoint& p) {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

double PlaneValue(const Eigen::Vector4d& plane, const Eigen::Vector3d& p) {
    return plane.head<3>().dot(p) + plane[3];
}

}  // namespace

void ZBuffer::Reset(const Window& window) {
    window_ = window;
    const std::size_t n = window.empty() ? 0
                                         : static_cast<std::size_t>(window.cols) *
                                               static_cast<std::size_t>(window.rows);
    inverse_depth_.assign(n, 0.0f);
    face_.assign(n, -1);
    const std::size_t rows = window.empty() ? 0 : static_cast<std::size_t>(window.rows);
    row_first_.assign(rows, std::numeric_limits<int>::max());
    row_last_.assign(rows, std::numeric_limits<int>::min());
}

void ZBuffer::Draw(const std::array<FixedPoint, 3>& corners, const InverseDepthPlane& plane,
                   std::int32_t face) {
    FixedPoint p0 = corners[0];
    FixedPoint p1 = corners[1];
    FixedPoint p2 = corners[2];
    const std::int64_t area = EdgeValue(p0, p1, p2);
    if (area == 0) return;
    if (area < 0) std::swap(p1, p2);

    const std::int64_t min_x = std::min({p0.x, p1.x, p2.x});
    const std::int64_t max_x = std::max({p0.x, p1.x, p2.x});
    const std::int64_t min_y = std::min({p0.y, p1.y, p2.y});
    const std::int64_t max_y = std::max({p0.y, p1.y, p2.y});
    const std::int64_t col_begin = std::max<std::int64_t>(CeilDiv(min_x, kSubpixel), window_.col0);
    const std::int64_t col_last =
        std::min<std::int64_t>(FloorDiv(max_x, kSubpixel), window_.col0 + window_.cols - 1);
    const std::int64_t row_begin = std::max<std::int64_t>(CeilDiv(min_y, kSubpixel), window_.row0);
    const std::int64_t row_last =
        std::min<std::int64_t>(FloorDiv(max_y, kSubpixel), window_.row0 + window_.rows - 1);
    if (col_begin > col_last || row_begin > row_last) return;

    // Edge i is the one opposite corner i, traversed so that the inside is positive. A centre
    // on the edge counts when moving it by (+e, +e^2) takes it inside: when the edge runs up
    // the image, or right along a row (a left or top edge; bias 0), and not otherwise (bias
    // -1): covered <=> every value + bias >= 0.
    const std::array<std::pair<FixedPoint, FixedPoint>, 3> edges = {
        std::pair{p1, p2}, std::pair{p2, p0}, std::pair{p0, p1}};
    const FixedPoint start{col_begin * kSubpixel, row_begin * kSubpixel};
    std::array<std::int64_t, 3> row_value{};
    std::array<std::int64_t, 3> step_col{};
    std::array<std::int64_t, 3> step_row{};
    for (int e = 0; e < 3; ++e) {
        const auto& [a, b] = edges[static_cast<std::size_t>(e)];
        const std::int64_t dx = b.x - a.x;
        const std::int64_t dy = b.y - a.y;
        const bool included = dy < 0 || (dy == 0 && dx > 0);
        const auto i = static_cast<std::size_t>(e);
        row_value[i] = EdgeValue(a, b, start) + (included ? 0 : -1);
        step_col[i] = -dy * kSubpixel;
        step_row[i] = dx * kSubpixel;
    }

    const auto stride = static_cast<std::size_t>(window_.cols);
    for (std::int64_t row = row_begin; row <= row_last; ++row) {
        std::int64_t w0 = row_value[0];
        std::int64_t w1 = row_value[1];
        std::int64_t w2 = row_value[2];
        const std::size_t base = static_cast<std::size_t>(row - window_.row0) * stride;
        const double row_term = plane.b * static_cast<double>(row) + plane.c;
        std::int64_t first = std::numeric_limits<std::int64_t>::max();
        std::int64_t last = std::numeric_limits<std::int64_t>::min();
        for (std::int64_t col = col_begin; col <= col_last; ++col) {
            if ((w0 | w1 | w2) >= 0) {
                const auto inverse =
                    static_cast<float>(plane.a * static_cast<double>(col) + row_term);
                const std::size_t at = base + static_cast<std::size_t>(col - window_.col0);
                if (inverse > inverse_depth_[at]) {
                    inverse_depth_[at] = inverse;
                    face_[at] = face;
                    first = std::min(first, col);
                    last = std::max(last, col);
                }
            }
            w0 += step_col[0];
            w1 += step_col[1];
            w2 += step_col[2];
        }
        if (first <= last) {
            const auto r = static_cast<std::size_t>(row - window_.row0);
            row_first_[r] = std::min(row_first_[r], static_cast<int>(first));
            row_last_[r] = std::max(row_last_[r], static_cast<int>(last));
        }
        row_value[0] += step_row[0];
        row_value[1] += step_row[1];
        row_value[2] += step_row[2];
    }
}

Window ZBuffer::Covered() const {
    int min_col = std::numeric_limits<int>::max();
    int max_col = std::numeric_limits<int>::min();
    int min_row = std::numeric_limits<int>::max();
    int max_row = std::numeric_limits<int>::min();
    for (std::size_t r = 0; r < row_first_.size(); ++r) {
        if (row_first_[r] > row_last_[r]) continue;
        const int row = window_.row0 + static_cast<int>(r);
        min_col = std::min(min_col, row_first_[r]);
        max_col = std::max(max_col, row_last_[r]);
        min_row = std::min(min_row, row);
        max_row = std::max(max_row, row);
    }
    if (max_col < min_col) return {};
    return {min_col, min_row, max_col - min_col + 1, max_row - min_row + 1};
}

Projector::Projector(const Intrinsics& intrinsics) : intrinsics_(intrinsics) {
    const double min_u = -kGuardBand;
    const double max_u = static_cast<double>(intrinsics.width - 1) + kGuardBand;
    const double min_v = -kGuardBand;
    const double max_v = static_cast<double>(intrinsics.height - 1) + kGuardBand;
    const double fx = intrinsics.fx;
    const double fy = intrinsics.fy;
    // u = fx x / z + cx >= min_u  <=>  fx x + (cx - min_u) z >= 0 for z > 0, and so on.
    planes_ = {Eigen::Vector4d(0.0, 0.0, 1.0, -kNearPlane),
               Eigen::Vector4d(fx, 0.0, intrinsics.cx - min_u, 0.0),
               Eigen::Vector4d(-fx, 0.0, max_u - intrinsics.cx, 0.0),
               Eigen::Vector4d(0.0, fy, intrinsics.cy - min_v, 0.0),
               Eigen::Vector4d(0.0, -fy, max_v - intrinsics.cy, 0.0)};
}

bool Projector::Inside(const Eigen::Vector3d& point) const {
    for (const auto& plane : planes_) {
        if (!(PlaneValue(plane, point) >= 0.0)) return false;
    }
    return true;
}

FixedPoint Projector::Project(const Eigen::Vector3d& point) const {
    const double u = intrinsics_.fx * point.x() / point.z() + intrinsics_.cx;
    const double v = intrinsics_.fy * point.y() / point.z() + intrinsics_.cy;
    constexpr auto scale = static_cast<double>(kSubpixel);
    return {std::llround(u * scale), std::llround(v * scale)};
}

void Projector::DrawClipped(const std::array<Eigen::Vector3d, 3>& corners,
                            const InverseDepthPlane& plane, std::int32_t face,
                            ZBuffer& zbuffer) const {
    // Sutherland-Hodgman: each plane adds at most one corner.
    constexpr std::size_t kMaxCorners = 3 + 5;
    std::array<Eigen::Vector3d, kMaxCorners> polygon;
    std::array<Eigen::Vector3d, kMaxCorners> clipped;
    std::size_t count = 3;
    std::copy(corners.begin(), corners.end(), polygon.begin());
    for (const auto& clip : planes_) {
        std::size_t out = 0;
        for (std::size_t i = 0; i < count; ++i) {
            const Eigen::Vector3d& a = polygon[i];
            const Eigen::Vector3d& b = polygon[(i + 1) % count];
            const double fa = PlaneValue(clip, a);
            const double fb = PlaneValue(clip, b);
            const bool a_in = fa >= 0.0;
            const bool b_in = fb >= 0.0;
            if (a_in) clipped[out++] = a;
            if (a_in != b_in) {
                // From the inside corner toward the outside one, whichever way the edge runs,
                // so that the two triangles sharing an edge cut it at the same point.
                const Eigen::Vector3d& in = a_in ? a : b;
                const Eigen::Vector3d& outside = a_in ? b : a;
                const double f_in = a_in ? fa : fb;
                const double f_out = a_in ? fb : fa;
                const double t = f_in / (f_in - f_out);
                clipped[out++] = in + t * (outside - in);
            }
        }
        count = out;
        if (count < 3) return;
        std::swap(polygon, clipped);
    }
    std::array<FixedPoint, kMaxCorners> projected;
    for (std::size_t i = 0; i < count; ++i) projected[i] = Project(polygon[i]);
    for (std::size_t i = 1; i + 1 < count; ++i) {
        zbuffer.Draw({projected[0], projected[i], projected[i + 1]}, plane, face);
    }
}

}  // namespace oe3d::camera::detail
