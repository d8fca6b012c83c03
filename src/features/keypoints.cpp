#include "oe3d/features/keypoints.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace oe3d::features {
namespace {

using Cell = std::array<std::int64_t, 3>;

// PCL's cell of one coordinate: floor of the float product with the float inverse leaf size.
std::int64_t CellOf(float coordinate, float inverse) {
    return static_cast<std::int64_t>(std::floor(coordinate * inverse));
}

}  // namespace

std::vector<std::uint32_t> VoxelKeypoints(std::span<const Eigen::Vector3f> points,
                                          const PointIndex& index, float voxel_size,
                                          KeypointMode mode) {
    std::vector<std::uint32_t> keypoints;
    if (points.empty()) return keypoints;
    const float inverse = 1.0f / voxel_size;

    // Each point's cell relative to the bounding box's minimum cell; sorting by (z, y, x) cell
    // is PCL's order of idx = x + y * dx + z * dx * dy, without its 32-bit overflow.
    Eigen::Vector3f min_p = points[0];
    for (const auto& p : points) min_p = min_p.cwiseMin(p);
    const Cell min_cell = {CellOf(min_p.x(), inverse), CellOf(min_p.y(), inverse),
                           CellOf(min_p.z(), inverse)};
    struct Entry {
        Cell key;  // (z, y, x) relative cell
        std::uint32_t point;
    };
    std::vector<Entry> entries(points.size());
    std::int64_t widest = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const auto& p = points[i];
        entries[i] = {{CellOf(p.z(), inverse) - min_cell[2], CellOf(p.y(), inverse) - min_cell[1],
                       CellOf(p.x(), inverse) - min_cell[0]},
                      static_cast<std::uint32_t>(i)};
        widest = std::max({widest, entries[i].key[0], entries[i].key[1], entries[i].key[2]});
    }
    // Relative cells are >= 0; below 2^21 each, (z, y, x) packed into one 64-bit number sorts
    // as the triple does, the point index breaking ties as below. Else the triples are sorted.
    constexpr std::int64_t kPackedCells = std::int64_t{1} << 21;
    if (widest < kPackedCells) {
        // Dim: (points) (z << 42 | y << 21 | x, point index).
        std::vector<std::pair<std::uint64_t, std::uint32_t>> packed(entries.size());
        for (std::size_t i = 0; i < entries.size(); ++i) {
            const Cell& key = entries[i].key;
            packed[i] = {(static_cast<std::uint64_t>(key[0]) << 42) |
                             (static_cast<std::uint64_t>(key[1]) << 21) |
                             static_cast<std::uint64_t>(key[2]),
                         entries[i].point};
        }
        std::sort(packed.begin(), packed.end());
        std::vector<Entry> sorted(entries.size());
        for (std::size_t i = 0; i < entries.size(); ++i) sorted[i] = entries[packed[i].second];
        entries.swap(sorted);
    } else {
        std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
            return a.key != b.key ? a.key < b.key : a.point < b.point;
        });
    }

    for (std::size_t first = 0; first < entries.size();) {
        std::size_t last = first + 1;
        while (last < entries.size() && entries[last].key == entries[first].key) ++last;
        Eigen::Vector3f target;
        if (mode == KeypointMode::kNearestToCentroid) {
            Eigen::Vector3d sum = Eigen::Vector3d::Zero();
            for (std::size_t e = first; e < last; ++e) {
                sum += points[entries[e].point].cast<double>();
            }
            target = (sum / static_cast<double>(last - first)).cast<float>();
        } else {
            const Cell& key = entries[first].key;
            const double leaf = voxel_size;
            target = Eigen::Vector3f(
                static_cast<float>((static_cast<double>(key[2] + min_cell[0]) + 0.5) * leaf),
                static_cast<float>((static_cast<double>(key[1] + min_cell[1]) + 0.5) * leaf),
                static_cast<float>((static_cast<double>(key[0] + min_cell[2]) + 0.5) * leaf));
        }
        keypoints.push_back(index.Nearest(target));
        first = last;
    }
    return keypoints;
}

}  // namespace oe3d::features
