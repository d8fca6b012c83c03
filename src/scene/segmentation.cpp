#include "oe3d/scene/segmentation.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "hull.h"
#include "oe3d/core/error.h"
#include "oe3d/core/random.h"

namespace oe3d::scene {
namespace {

constexpr double kPi = 3.14159265358979323846;

void Require(bool ok, const std::string& problem) {
    if (!ok) throw InvalidArgument("scene segmentation: " + problem);
}

bool Finite(float value) { return std::isfinite(value); }

// Least-squares plane through `indices` of `points`: the normal is the covariance's
// eigenvector of least eigenvalue. Returns nullopt for fewer than three points.
std::optional<Plane> LeastSquaresPlane(const std::vector<Eigen::Vector3f>& points,
                                       const std::vector<int>& indices) {
    if (indices.size() < 3) return std::nullopt;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i : indices) mean += points[i].cast<double>();
    mean /= static_cast<double>(indices.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (int i : indices) {
        const Eigen::Vector3d q = points[i].cast<double>() - mean;
        covariance.noalias() += q * q.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    if (solver.info() != Eigen::Success) return std::nullopt;
    const Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
    Plane plane;
    plane.normal = normal.cast<float>();
    plane.d = static_cast<float>(-normal.dot(mean));
    return plane;
}

std::vector<int> Inliers(const std::vector<Eigen::Vector3f>& points, const Plane& plane,
                         float band) {
    std::vector<int> inliers;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (std::abs(plane.SignedDistance(points[i])) <= band) {
            inliers.push_back(static_cast<int>(i));
        }
    }
    return inliers;
}

class DisjointSets {
  public:
    explicit DisjointSets(std::size_t n) : parent_(n) {
        std::iota(parent_.begin(), parent_.end(), 0u);
    }
    std::uint32_t Find(std::uint32_t x) {
        while (parent_[x] != x) {
            parent_[x] = parent_[parent_[x]];
            x = parent_[x];
        }
        return x;
    }
    void Union(std::uint32_t a, std::uint32_t b) {
        a = Find(a);
        b = Find(b);
        if (a != b) parent_[std::max(a, b)] = std::min(a, b);
    }

  private:
    std::vector<std::uint32_t> parent_;
};

}  // namespace

void SegmentationParams::Validate() const {
    Require(up.allFinite(), "up axis must be finite");
    Require(
        Finite(max_plane_angle_deg) && max_plane_angle_deg > 0.0f && max_plane_angle_deg <= 90.0f,
        "max_plane_angle_deg must be in (0, 90], got " + std::to_string(max_plane_angle_deg));
    Require(Finite(plane_distance) && plane_distance > 0.0f,
            "plane_distance must be positive, got " + std::to_string(plane_distance));
    Require(ransac_iterations >= 1 && ransac_iterations <= 10'000'000,
            "ransac_iterations must be in [1, 1e7], got " + std::to_string(ransac_iterations));
    Require(ransac_confidence > 0.0 && ransac_confidence < 1.0,
            "ransac_confidence must be in (0, 1), got " + std::to_string(ransac_confidence));
    Require(plane_sample_points >= 3,
            "plane_sample_points must be at least 3, got " + std::to_string(plane_sample_points));
    Require(
        Finite(min_height) && Finite(max_height) && min_height >= 0.0f && max_height > min_height,
        "heights must satisfy 0 <= min_height < max_height, got " + std::to_string(min_height) +
            " and " + std::to_string(max_height));
    Require(Finite(cluster_tolerance) && cluster_tolerance > 1e-4f,
            "cluster_tolerance must be above 0.0001 m, got " + std::to_string(cluster_tolerance));
    Require(min_cluster_size >= 1 && max_cluster_size >= min_cluster_size,
            "cluster sizes must satisfy 1 <= min_cluster_size <= max_cluster_size, got " +
                std::to_string(min_cluster_size) + " and " + std::to_string(max_cluster_size));
    Require(segmenter == Segmenter::kEuclidean || segmenter == Segmenter::kConvex,
            "unknown segmenter");
    if (segmenter == Segmenter::kConvex) convex.Validate();
}

std::string SegmenterName(Segmenter segmenter) {
    return segmenter == Segmenter::kEuclidean ? "euclidean" : "convex";
}

Segmenter ParseSegmenter(std::string_view name) {
    if (name == "euclidean") return Segmenter::kEuclidean;
    if (name == "convex") return Segmenter::kConvex;
    throw InvalidArgument("scene segmentation: unknown segmenter '" + std::string(name) +
                          "' (expected euclidean or convex)");
}

std::pair<Eigen::Vector3f, Eigen::Vector3f> PlaneBasis(const Plane& plane) {
    const Eigen::Vector3f n = plane.normal.normalized();
    // The coordinate axis least aligned with n seeds u.
    Eigen::Index axis = 0;
    n.cwiseAbs().minCoeff(&axis);
    const Eigen::Vector3f seed = Eigen::Vector3f::Unit(axis);
    const Eigen::Vector3f u = (seed - seed.dot(n) * n).normalized();
    const Eigen::Vector3f v = n.cross(u);
    return {u, v};
}

Eigen::Vector3f UpAxis(const io::PointCloud& cloud, const SegmentationParams& params) {
    if (params.up.squaredNorm() > 0.0f) return params.up.normalized();
    return (cloud.sensor_orientation.normalized() * Eigen::Vector3f(0.0f, -1.0f, 0.0f))
        .normalized();
}

Plane FitTablePlane(const io::PointCloud& scene, const SegmentationParams& params) {
    params.Validate();
    const auto& points = scene.points;
    if (points.size() < 3) {
        throw InvalidInput("scene segmentation: the scene has " + std::to_string(points.size()) +
                           " points, too few for a table plane");
    }
    const Eigen::Vector3f up = UpAxis(scene, params);
    const float min_cos =
        static_cast<float>(std::cos(static_cast<double>(params.max_plane_angle_deg) * kPi / 180.0));
    Rng rng(params.seed);

    // The sample on which hypotheses are scored (with replacement; deterministic in the seed).
    std::vector<Eigen::Vector3f> sample;
    if (points.size() <= static_cast<std::size_t>(params.plane_sample_points)) {
        sample = points;
    } else {
        sample.reserve(static_cast<std::size_t>(params.plane_sample_points));
        for (int i = 0; i < params.plane_sample_points; ++i) {
            sample.push_back(points[static_cast<std::size_t>(rng.Below(points.size()))]);
        }
    }

    std::optional<Plane> best;
    std::size_t best_count = 0;
    // Adaptive termination (Hartley and Zisserman, section 4.7): stop once a sample of three
    // inliers of the best plane has been drawn with probability ransac_confidence.
    double needed = static_cast<double>(params.ransac_iterations);
    for (int iteration = 0; iteration < params.ransac_iterations && iteration < needed;
         ++iteration) {
        const auto& a = sample[static_cast<std::size_t>(rng.Below(sample.size()))];
        const auto& b = sample[static_cast<std::size_t>(rng.Below(sample.size()))];
        const auto& c = sample[static_cast<std::size_t>(rng.Below(sample.size()))];
        Eigen::Vector3f normal = (b - a).cross(c - a);
        const float length = normal.norm();
        if (!(length > 1e-9f)) continue;
        normal /= length;
        if (std::abs(normal.dot(up)) < min_cos) continue;
        const float d = -normal.dot(a);
        std::size_t count = 0;
        for (const auto& p : sample) {
            count += std::abs(normal.dot(p) + d) <= params.plane_distance ? 1u : 0u;
        }
        if (count > best_count) {
            best_count = count;
            best = Plane{normal, d};
            const double w = static_cast<double>(count) / static_cast<double>(sample.size());
            const double miss = 1.0 - w * w * w;
            if (miss <= 0.0) break;
            needed = std::log(1.0 - params.ransac_confidence) / std::log(miss);
        }
    }
    if (!best || best_count < 3) {
        throw InvalidInput("scene segmentation: no plane within " +
                           std::to_string(params.max_plane_angle_deg) +
                           " degrees of the up axis (is the up axis right?)");
    }

    // Least-squares refinement on the inliers in the whole scene, twice; a refinement that
    // leaves the normal constraint is not taken.
    Plane plane = *best;
    for (int round = 0; round < 2; ++round) {
        const auto refined =
            LeastSquaresPlane(points, Inliers(points, plane, params.plane_distance));
        if (!refined || std::abs(refined->normal.dot(up)) < min_cos) break;
        plane = *refined;
    }
    // Orient the normal toward the camera (toward up when the camera lies on the plane).
    const float origin_side = plane.SignedDistance(scene.sensor_origin);
    const bool flip =
        std::abs(origin_side) > 1e-6f ? origin_side < 0.0f : plane.normal.dot(up) < 0.0f;
    if (flip) {
        plane.normal = -plane.normal;
        plane.d = -plane.d;
    }
    return plane;
}

std::vector<std::vector<int>> EuclideanClusters(const std::vector<Eigen::Vector3f>& points,
                                                float tolerance, int min_size, int max_size) {
    if (!(tolerance > 0.0f) || !std::isfinite(tolerance)) {
        throw InvalidArgument("scene segmentation: cluster tolerance must be positive");
    }
    if (points.empty()) return {};
    if (points.size() > std::numeric_limits<std::uint32_t>::max() / 2) {
        throw InvalidInput("scene segmentation: too many points to cluster");
    }
    // Cells small enough that any two points in one cell are closer than the tolerance, so a
    // cell is connected; two cells are then joined when any pair of their points is.
    const double cell = static_cast<double>(tolerance) / std::sqrt(3.0) * 0.999;
    const double tolerance2 = static_cast<double>(tolerance) * tolerance;
    constexpr std::int64_t kOffset = 1 << 20;
    constexpr int kBits = 21;
    const auto key_of = [&](const Eigen::Vector3i& c) {
        return (static_cast<std::uint64_t>(c.x() + kOffset) << (2 * kBits)) |
               (static_cast<std::uint64_t>(c.y() + kOffset) << kBits) |
               static_cast<std::uint64_t>(c.z() + kOffset);
    };
    std::vector<Eigen::Vector3i> cells(points.size());
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        for (int axis = 0; axis < 3; ++axis) {
            const double index = std::floor(static_cast<double>(points[i][axis]) / cell);
            if (!(std::abs(index) < static_cast<double>(kOffset - 4))) {
                throw InvalidInput("scene segmentation: a point lies too far from the origin (" +
                                   std::to_string(points[i][axis]) + " m) to cluster");
            }
            cells[i][axis] = static_cast<int>(index);
        }
        keyed[i] = {key_of(cells[i]), static_cast<std::uint32_t>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    // Cell c holds keyed[start[c] .. start[c + 1]).
    std::vector<std::uint64_t> cell_keys;
    std::vector<std::uint32_t> start;
    for (std::size_t i = 0; i < keyed.size(); ++i) {
        if (i == 0 || keyed[i].first != keyed[i - 1].first) {
            cell_keys.push_back(keyed[i].first);
            start.push_back(static_cast<std::uint32_t>(i));
        }
    }
    start.push_back(static_cast<std::uint32_t>(keyed.size()));

    // Offsets to the cells that can hold a point closer than the tolerance, each unordered
    // pair once (lexicographically positive offsets).
    std::vector<Eigen::Vector3i> offsets;
    for (int dx = -2; dx <= 2; ++dx) {
        for (int dy = -2; dy <= 2; ++dy) {
            for (int dz = -2; dz <= 2; ++dz) {
                if (std::tie(dx, dy, dz) <= std::tuple(0, 0, 0)) continue;
                double gap2 = 0.0;
                for (int d : {dx, dy, dz}) {
                    const double gap = std::max(0, std::abs(d) - 1) * cell;
                    gap2 += gap * gap;
                }
                if (gap2 < tolerance2) offsets.emplace_back(dx, dy, dz);
            }
        }
    }

    // Joins cells a and b when a pair of their points is closer than the tolerance. Points of
    // a farther from b's cell box than the tolerance are skipped.
    DisjointSets sets(cell_keys.size());
    const auto join_if_close = [&](std::size_t a, std::size_t b) {
        const auto ra = sets.Find(static_cast<std::uint32_t>(a));
        const auto rb = sets.Find(static_cast<std::uint32_t>(b));
        if (ra == rb) return;
        const Eigen::Vector3i& cb = cells[keyed[start[b]].second];
        const Eigen::Vector3d low = cb.cast<double>() * cell;
        const Eigen::Vector3d high = low + Eigen::Vector3d::Constant(cell);
        for (std::uint32_t i = start[a]; i < start[a + 1]; ++i) {
            const Eigen::Vector3f& p = points[keyed[i].second];
            const Eigen::Vector3d pd = p.cast<double>();
            const Eigen::Vector3d outside =
                (low - pd).cwiseMax(pd - high).cwiseMax(Eigen::Vector3d::Zero());
            if (outside.squaredNorm() >= tolerance2) continue;
            for (std::uint32_t j = start[b]; j < start[b + 1]; ++j) {
                if (static_cast<double>((points[keyed[j].second] - p).squaredNorm()) < tolerance2) {
                    sets.Union(ra, rb);
                    return;
                }
            }
        }
    };
    // Nearest cells first: most farther pairs are then already joined and cost nothing.
    for (const bool near : {true, false}) {
        for (std::size_t a = 0; a < cell_keys.size(); ++a) {
            const Eigen::Vector3i& ca = cells[keyed[start[a]].second];
            for (const auto& offset : offsets) {
                if ((offset.cwiseAbs().maxCoeff() <= 1) != near) continue;
                const std::uint64_t key = key_of(ca + offset);
                const auto found = std::lower_bound(cell_keys.begin(), cell_keys.end(), key);
                if (found == cell_keys.end() || *found != key) continue;
                join_if_close(a, static_cast<std::size_t>(found - cell_keys.begin()));
            }
        }
    }

    std::vector<std::vector<int>> by_root(cell_keys.size());
    for (std::size_t c = 0; c < cell_keys.size(); ++c) {
        auto& members = by_root[sets.Find(static_cast<std::uint32_t>(c))];
        for (std::uint32_t i = start[c]; i < start[c + 1]; ++i) {
            members.push_back(static_cast<int>(keyed[i].second));
        }
    }
    std::vector<std::vector<int>> clusters;
    for (auto& members : by_root) {
        const auto size = static_cast<std::int64_t>(members.size());
        if (size == 0 || size < min_size || size > max_size) continue;
        std::sort(members.begin(), members.end());
        clusters.push_back(std::move(members));
    }
    std::sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
        return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
    });
    return clusters;
}

io::PointCloud SelectPoints(const io::PointCloud& cloud, const std::vector<int>& indices) {
    io::PointCloud out;
    const auto take = [&](const auto& from, auto& to) {
        if (from.size() != cloud.points.size()) return;
        to.reserve(indices.size());
        for (int i : indices) to.push_back(from[static_cast<std::size_t>(i)]);
    };
    take(cloud.points, out.points);
    take(cloud.normals, out.normals);
    take(cloud.colours, out.colours);
    take(cloud.labels, out.labels);
    take(cloud.image_coords, out.image_coords);
    // An organized scene's pixels become the object's image coordinates (imX, imY), as the
    // Washington RGB-D views carry them; the object itself is unorganized.
    if (cloud.organized() && out.image_coords.empty() && cloud.pixel.size() == cloud.size() &&
        cloud.width > 0) {
        out.image_coords.reserve(indices.size());
        for (int i : indices) {
            const int pixel = cloud.pixel[static_cast<std::size_t>(i)];
            out.image_coords.emplace_back(pixel % cloud.width, pixel / cloud.width);
        }
    }
    out.width = static_cast<int>(out.points.size());
    out.height = 1;
    out.sensor_origin = cloud.sensor_origin;
    out.sensor_orientation = cloud.sensor_orientation;
    return out;
}

std::vector<int> ObjectPoints(const io::PointCloud& scene, const Plane& plane,
                              const std::vector<Eigen::Vector2f>& hull,
                              const SegmentationParams& params) {
    const auto& points = scene.points;
    const auto [u, v] = PlaneBasis(plane);
    // A quick yes first: every k-th hull vertex spans a convex polygon inside the hull; a point
    // more than a micrometre inside each of its (at most 8) edges is that far inside every hull
    // edge too, far beyond the rounding of InsideConvex's products (~1e-15 m here), so
    // InsideConvex would say yes. Every other point gets InsideConvex itself.
    struct Edge {
        double ox, oy, ex, ey, length;
    };
    std::vector<Edge> inner;
    if (hull.size() >= 12) {
        const std::size_t step = (hull.size() + 7) / 8;
        std::vector<Eigen::Vector2f> corners;
        for (std::size_t k = 0; k < hull.size(); k += step) corners.push_back(hull[k]);
        for (std::size_t k = 0; k < corners.size(); ++k) {
            const auto& o = corners[k];
            const auto& a = corners[(k + 1) % corners.size()];
            const double ex = static_cast<double>(a.x()) - o.x();
            const double ey = static_cast<double>(a.y()) - o.y();
            inner.push_back({o.x(), o.y(), ex, ey, std::hypot(ex, ey)});
        }
    }
    constexpr double kMargin = 1e-6;  // metres
    const auto surely_inside = [&](const Eigen::Vector2f& p) {
        if (inner.empty()) return false;
        for (const Edge& e : inner) {
            const double cross = e.ex * (p.y() - e.oy) - e.ey * (p.x() - e.ox);
            if (!(cross > kMargin * e.length)) return false;
        }
        return true;
    };
    std::vector<int> candidates;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const float height = plane.SignedDistance(points[i]);
        if (height < params.min_height || height > params.max_height) continue;
        const Eigen::Vector2f p(u.dot(points[i]), v.dot(points[i]));
        if (!surely_inside(p) && !internal::InsideConvex(hull, p)) continue;
        candidates.push_back(static_cast<int>(i));
    }
    return candidates;
}

Segmentation SegmentTableTop(const io::PointCloud& scene, const SegmentationParams& params) {
    params.Validate();
    Segmentation result;
    result.plane = FitTablePlane(scene, params);
    const Plane& plane = result.plane;
    const auto& points = scene.points;
    result.table_indices = Inliers(points, plane, params.plane_distance);

    const auto [u, v] = PlaneBasis(plane);
    std::vector<Eigen::Vector2f> projected;
    projected.reserve(result.table_indices.size());
    for (int i : result.table_indices) {
        projected.emplace_back(u.dot(points[i]), v.dot(points[i]));
    }
    result.hull = internal::ConvexHull(std::move(projected));

    const std::vector<int> candidates = ObjectPoints(scene, plane, result.hull, params);
    std::vector<Eigen::Vector3f> candidate_points;
    candidate_points.reserve(candidates.size());
    for (int i : candidates) candidate_points.push_back(points[i]);

    std::vector<std::array<std::uint8_t, 3>> candidate_colours;
    if (params.segmenter == Segmenter::kConvex && scene.has_colour()) {
        candidate_colours.reserve(candidates.size());
        for (int i : candidates) candidate_colours.push_back(scene.colours[i]);
    }
    const auto clusters =
        params.segmenter == Segmenter::kEuclidean
            ? EuclideanClusters(candidate_points, params.cluster_tolerance, params.min_cluster_size,
                                params.max_cluster_size)
            : ConvexSegments(
                  candidate_points, candidate_colours, scene.sensor_origin, params.convex,
                  params.min_cluster_size, params.max_cluster_size,
                  Eigen::Vector4f(plane.normal.x(), plane.normal.y(), plane.normal.z(), plane.d));
    const bool has_pixels =
        scene.organized() && scene.pixel.size() == scene.size() && scene.width > 0;
    for (const auto& cluster : clusters) {
        SegmentedObject object;
        object.indices.reserve(cluster.size());
        for (int c : cluster) object.indices.push_back(candidates[static_cast<std::size_t>(c)]);
        object.cloud = SelectPoints(scene, object.indices);
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        object.min = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
        object.max = Eigen::Vector3f::Constant(std::numeric_limits<float>::lowest());
        ImageBox box{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), -1, -1};
        for (int i : object.indices) {
            const auto& p = points[i];
            sum += p.cast<double>();
            object.min = object.min.cwiseMin(p);
            object.max = object.max.cwiseMax(p);
            object.height = std::max(object.height, plane.SignedDistance(p));
            if (has_pixels) {
                const int pixel = scene.pixel[static_cast<std::size_t>(i)];
                const int col = pixel % scene.width;
                const int row = pixel / scene.width;
                box.col_min = std::min(box.col_min, col);
                box.col_max = std::max(box.col_max, col);
                box.row_min = std::min(box.row_min, row);
                box.row_max = std::max(box.row_max, row);
            }
        }
        object.centroid = (sum / static_cast<double>(object.indices.size())).cast<float>();
        if (has_pixels) object.box = box;
        result.objects.push_back(std::move(object));
    }
    return result;
}

}  // namespace oe3d::scene
