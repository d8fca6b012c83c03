// The depth camera's rasteriser (depth_camera.h): triangles in the camera frame, clipped to the
// near plane and a guard band around the image, projected, snapped to 1/256 pixel and scan
// converted at pixel centres with integer edge functions and the top-left rule, into a z-buffer
// that keeps, per pixel, the nearest triangle (the largest inverse depth).
//
// Exactness: a pixel centre on an edge shared by two triangles passes exactly one of them,
// because the edge functions of the two are exact negatives of each other (integers) and the
// tie rule is antisymmetric in the edge's direction; it is the rule that moves every centre by
// (+e, +e^2) for an infinitesimal e (right, then down: the top-left rule), so a centre on a
// shared corner is also counted once.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "oe3d/camera/depth_camera.h"

namespace oe3d::camera::detail {

// Image coordinates in 1/kSubpixel pixel; the pixel (col, row) has its centre at
// (col * kSubpixel, row * kSubpixel).
inline constexpr int kSubpixelBits = 8;
inline constexpr std::int64_t kSubpixel = std::int64_t{1} << kSubpixelBits;

struct FixedPoint {
    std::int64_t x = 0;
    std::int64_t y = 0;
};

// The inverse depth on one triangle's plane, affine in the image: 1/z = a u + b v + c.
struct InverseDepthPlane {
    double a = 0.0;
    double b = 0.0;
    double c = 0.0;

    double At(double u, double v) const { return a * u + b * v + c; }
};

// Columns [col0, col0 + cols) and rows [row0, row0 + rows) of the image.
struct Window {
    int col0 = 0;
    int row0 = 0;
    int cols = 0;
    int rows = 0;

    bool empty() const { return cols <= 0 || rows <= 0; }
    bool Contains(int col, int row) const {
        return col >= col0 && col < col0 + cols && row >= row0 && row < row0 + rows;
    }
};

class ZBuffer {
  public:
    // Clears the buffer over `window` (no face anywhere).
    void Reset(const Window& window);

    // Scan converts one triangle (either winding; zero area draws nothing) and keeps, at each
    // covered pixel centre inside the window, `face` where its inverse depth is larger than the
    // buffer's (the first drawn wins a tie).
    void Draw(const std::array<FixedPoint, 3>& corners, const InverseDepthPlane& plane,
              std::int32_t face);

    // The face nearest at the pixel, or -1 (none, or outside the window).
    std::int32_t FaceAt(int col, int row) const {
        if (!window_.Contains(col, row)) return -1;
        return face_[static_cast<std::size_t>(row - window_.row0) *
                         static_cast<std::size_t>(window_.cols) +
                     static_cast<std::size_t>(col - window_.col0)];
    }

    // The bounding box of the pixels holding a face (empty when none does).
    Window Covered() const;
    // The first and last columns holding a face in `row` (first > last: none, or outside).
    std::pair<int, int> RowSpan(int row) const {
        if (row < window_.row0 || row >= window_.row0 + window_.rows) return {1, 0};
        const auto r = static_cast<std::size_t>(row - window_.row0);
        return {row_first_[r], row_last_[r]};
    }

  private:
    Window window_;
    std::vector<float> inverse_depth_;  // Dim: (rows, cols), row-major
    std::vector<std::int32_t> face_;    // Dim: (rows, cols), -1 for none
    std::vector<int> row_first_;        // Dim: (rows)
    std::vector<int> row_last_;         // Dim: (rows)
};

// Projection of camera-frame points and clipping of triangles that reach behind the near plane
// or beyond the guard band (where fixed-point coordinates would overflow).
class Projector {
  public:
    explicit Projector(const Intrinsics& intrinsics);

    // In front of the near plane and inside the guard band: Project may be called.
    bool Inside(const Eigen::Vector3d& point) const;
    FixedPoint Project(const Eigen::Vector3d& point) const;

    // Clips the triangle (camera frame) to the near plane and the guard band, and draws the
    // pieces that remain.
    void DrawClipped(const std::array<Eigen::Vector3d, 3>& corners, const InverseDepthPlane& plane,
                     std::int32_t face, ZBuffer& zbuffer) const;

  private:
    // The clip planes as affine functions of a camera-frame point p: f(p) = n . (p, 1) >= 0
    // inside. Near plane first, then u >= min, u <= max, v >= min, v <= max.
    std::array<Eigen::Vector4d, 5> planes_;
    Intrinsics intrinsics_;
};

}  // namespace oe3d::camera::detail
