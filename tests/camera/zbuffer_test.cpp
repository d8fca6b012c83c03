// The rasteriser's coverage rule (src/camera/zbuffer.h): triangles that tile a region cover
// every pixel centre inside it exactly once, also where edges and corners lie exactly on
// centres, whatever the triangles' winding.
#include "zbuffer.h"

#include <gtest/gtest.h>

#include <vector>

#include "oe3d/core/random.h"

namespace oe3d::camera::detail {
namespace {

constexpr int kSize = 64;  // the window, pixels

// How many of `triangles` cover each pixel centre of a kSize x kSize window.
std::vector<int> CoverageCounts(const std::vector<std::array<FixedPoint, 3>>& triangles) {
    std::vector<int> counts(kSize * kSize, 0);
    ZBuffer zbuffer;
    for (const auto& triangle : triangles) {
        zbuffer.Reset({0, 0, kSize, kSize});
        zbuffer.Draw(triangle, {0.0, 0.0, 1.0}, 0);
        for (int row = 0; row < kSize; ++row) {
            for (int col = 0; col < kSize; ++col) {
                if (zbuffer.FaceAt(col, row) == 0) ++counts[row * kSize + col];
            }
        }
    }
    return counts;
}

// A lattice of (cells + 1)^2 points spanning [lo, hi]^2 pixels, interior points moved by up to
// `jitter` (1/256 pixel), split into triangles with random diagonals and windings.
std::vector<std::array<FixedPoint, 3>> Tiling(int cells, int lo, int hi, std::int64_t jitter,
                                              std::uint64_t seed) {
    Rng rng(seed);
    const int n = cells + 1;
    std::vector<FixedPoint> points(static_cast<std::size_t>(n * n));
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            FixedPoint p{(lo + (hi - lo) * i / cells) * kSubpixel,
                         (lo + (hi - lo) * j / cells) * kSubpixel};
            if (jitter > 0 && i > 0 && j > 0 && i < cells && j < cells) {
                const auto span = static_cast<std::uint64_t>(2 * jitter + 1);
                p.x += static_cast<std::int64_t>(rng.Below(span)) - jitter;
                p.y += static_cast<std::int64_t>(rng.Below(span)) - jitter;
            }
            points[static_cast<std::size_t>(j * n + i)] = p;
        }
    }
    std::vector<std::array<FixedPoint, 3>> triangles;
    const auto add = [&](FixedPoint a, FixedPoint b, FixedPoint c) {
        if (rng.Below(2) == 0) std::swap(b, c);
        triangles.push_back({a, b, c});
    };
    for (int j = 0; j < cells; ++j) {
        for (int i = 0; i < cells; ++i) {
            const auto at = [&](int di, int dj) {
                return points[static_cast<std::size_t>((j + dj) * n + i + di)];
            };
            if (rng.Below(2) == 0) {
                add(at(0, 0), at(1, 0), at(1, 1));
                add(at(0, 0), at(1, 1), at(0, 1));
            } else {
                add(at(0, 0), at(1, 0), at(0, 1));
                add(at(1, 0), at(1, 1), at(0, 1));
            }
        }
    }
    return triangles;
}

void ExpectEachInnerCentreOnce(const std::vector<int>& counts, int lo, int hi) {
    for (int row = 0; row < kSize; ++row) {
        for (int col = 0; col < kSize; ++col) {
            const int count = counts[row * kSize + col];
            const bool inner = col > lo && col < hi && row > lo && row < hi;
            if (inner) {
                EXPECT_EQ(count, 1) << "pixel " << col << "," << row;
            } else {
                EXPECT_LE(count, 1) << "pixel " << col << "," << row;
            }
        }
    }
}

// Corners on pixel centres: every edge runs through centres (rows, columns, diagonals).
TEST(ZBuffer, TrianglesOnPixelCentresCoverEachCentreOnce) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        ExpectEachInnerCentreOnce(CoverageCounts(Tiling(8, 4, 60, 0, seed)), 4, 60);
    }
}

// Corners moved by up to two pixels in 1/256 steps: arbitrary slopes.
TEST(ZBuffer, JitteredTrianglesCoverEachCentreOnce) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        ExpectEachInnerCentreOnce(CoverageCounts(Tiling(8, 4, 60, 2 * kSubpixel, seed)), 4, 60);
    }
}

// A fan of 12 triangles around a corner on a pixel centre: that centre is counted once.
TEST(ZBuffer, AFanAroundACentreCountsItOnce) {
    const FixedPoint hub{32 * kSubpixel, 32 * kSubpixel};
    std::vector<FixedPoint> rim;
    for (int k = 0; k < 12; ++k) {
        const double a = 2.0 * 3.14159265358979 * k / 12.0;
        rim.push_back({hub.x + std::llround(20.0 * kSubpixel * std::cos(a)),
                       hub.y + std::llround(20.0 * kSubpixel * std::sin(a))});
    }
    std::vector<std::array<FixedPoint, 3>> fan;
    for (int k = 0; k < 12; ++k) fan.push_back({hub, rim[k], rim[(k + 1) % 12]});
    const std::vector<int> counts = CoverageCounts(fan);
    EXPECT_EQ(counts[32 * kSize + 32], 1);
    for (int row = 22; row <= 42; ++row) {
        for (int col = 22; col <= 42; ++col) EXPECT_EQ(counts[row * kSize + col], 1);
    }
}

// The nearer triangle wins wherever two overlap; a zero-area one draws nothing.
TEST(ZBuffer, KeepsTheNearestFace) {
    ZBuffer zbuffer;
    zbuffer.Reset({0, 0, kSize, kSize});
    const std::array<FixedPoint, 3> big = {FixedPoint{0, 0}, FixedPoint{63 * kSubpixel, 0},
                                           FixedPoint{0, 63 * kSubpixel}};
    zbuffer.Draw(big, {0.0, 0.0, 1.0}, 1);  // depth 1
    zbuffer.Draw(big, {0.0, 0.0, 0.5}, 2);  // depth 2: behind
    EXPECT_EQ(zbuffer.FaceAt(5, 5), 1);
    zbuffer.Draw(big, {0.0, 0.0, 2.0}, 3);  // depth 0.5: in front
    EXPECT_EQ(zbuffer.FaceAt(5, 5), 3);
    EXPECT_EQ(zbuffer.FaceAt(60, 60), -1);
    EXPECT_EQ(zbuffer.FaceAt(-1, 5), -1);
    zbuffer.Draw({FixedPoint{0, 0}, FixedPoint{kSubpixel, kSubpixel},
                  FixedPoint{2 * kSubpixel, 2 * kSubpixel}},
                 {0.0, 0.0, 10.0}, 4);
    EXPECT_EQ(zbuffer.FaceAt(1, 1), 3);
    const Window covered = zbuffer.Covered();
    EXPECT_EQ(covered.col0, 0);
    EXPECT_EQ(covered.row0, 0);
    EXPECT_EQ(covered.cols, 63);  // the hypotenuse is a bottom-right edge: its centres are out
}

}  // namespace
}  // namespace oe3d::camera::detail
