#include "oe3d/scene/convex_segmentation.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <tuple>
#include <utility>

#include "hull.h"
#include "oe3d/core/error.h"

namespace oe3d::scene {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Seed cells holding fewer voxels seed no patch (their voxels join a neighbour's patch).
constexpr int kMinSeedVoxels = 4;
// Patches grow at most this many seed resolutions from their centre.
constexpr float kMaxGrowth = 1.5f;

void Require(bool ok, const std::string& problem) {
    if (!ok) throw InvalidArgument("convex segmentation: " + problem);
}

bool Positive(float value) { return std::isfinite(value) && value > 0.0f; }

// Zeroth, first and second moments of a set of points (double: the covariance is their
// difference at metre scale).
struct Moments {
    double n = 0.0;
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();

    void Add(const Eigen::Vector3f& p) {
        const Eigen::Vector3d q = p.cast<double>();
        n += 1.0;
        s += q;
        ss.noalias() += q * q.transpose();
    }
    void Add(const Moments& other) {
        n += other.n;
        s += other.s;
        ss += other.ss;
    }
    Eigen::Vector3d Mean() const { return s / n; }
    // The least-squares normal (smallest eigenvector of the covariance), oriented toward
    // `viewpoint`; false when degenerate.
    bool Normal(const Eigen::Vector3f& viewpoint, Eigen::Vector3f* normal) const {
        if (n < 3.0) return false;
        const Eigen::Vector3d mean = Mean();
        const Eigen::Matrix3d covariance = ss / n - mean * mean.transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
        solver.computeDirect(covariance);
        const Eigen::Vector3d eigenvalues = solver.eigenvalues();
        if (!(eigenvalues(1) > 1e-12)) return false;  // a line or a point
        Eigen::Vector3d v = solver.eigenvectors().col(0);
        if (!v.allFinite() || v.norm() < 0.5) return false;
        v.normalize();
        if ((viewpoint.cast<double>() - mean).dot(v) < 0.0) v = -v;
        *normal = v.cast<float>();
        return true;
    }
};

class DisjointSets {
  public:
    explicit DisjointSets(std::size_t n) : parent_(n) {
        std::iota(parent_.begin(), parent_.end(), 0);
    }
    int Find(int x) {
        while (parent_[static_cast<std::size_t>(x)] != x) {
            auto& p = parent_[static_cast<std::size_t>(x)];
            p = parent_[static_cast<std::size_t>(p)];
            x = p;
        }
        return x;
    }
    void Union(int a, int b) {
        a = Find(a);
        b = Find(b);
        if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }

  private:
    std::vector<int> parent_;
};

constexpr std::int64_t kOffset = 1 << 20;
constexpr int kBits = 21;

std::uint64_t KeyOf(const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(c.x() + kOffset) << (2 * kBits)) |
           (static_cast<std::uint64_t>(c.y() + kOffset) << kBits) |
           static_cast<std::uint64_t>(c.z() + kOffset);
}

Eigen::Vector3i CellOf(const Eigen::Vector3f& p, double size) {
    Eigen::Vector3i cell;
    for (int axis = 0; axis < 3; ++axis) {
        const double index = std::floor(static_cast<double>(p[axis]) / size);
        if (!(std::abs(index) < static_cast<double>(kOffset - 4))) {
            throw InvalidInput("convex segmentation: a point lies too far from the origin (" +
                               std::to_string(p[axis]) + " m) to segment");
        }
        cell[axis] = static_cast<int>(index);
    }
    return cell;
}

struct Voxels {
    std::vector<int> of_point;              // voxel of each point
    std::vector<Moments> moments;           // of the voxel's points
    std::vector<Eigen::Vector3f> centroid;  //
    std::vector<Eigen::Vector3f> normal;    // over the voxel and its neighbours
    std::vector<Eigen::Vector3f> colour;    // mean rgb in [0, 1]
    std::vector<std::uint32_t> first;       // neighbours of v: adjacent[first[v] .. first[v+1])
    std::vector<int> adjacent;

    std::size_t size() const { return centroid.size(); }
};

Voxels MakeVoxels(std::span<const Eigen::Vector3f> points,
                  std::span<const std::array<std::uint8_t, 3>> colours,
                  const Eigen::Vector3f& viewpoint, double resolution) {
    Voxels voxels;
    std::vector<Eigen::Vector3i> cells(points.size());
    std::vector<std::pair<std::uint64_t, int>> keyed(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        cells[i] = CellOf(points[i], resolution);
        keyed[i] = {KeyOf(cells[i]), static_cast<int>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    std::vector<std::uint64_t> keys;
    std::vector<Eigen::Vector3i> voxel_cells;
    voxels.of_point.assign(points.size(), -1);
    std::vector<Eigen::Vector3d> colour_sums;
    for (std::size_t k = 0; k < keyed.size(); ++k) {
        if (k == 0 || keyed[k].first != keyed[k - 1].first) {
            keys.push_back(keyed[k].first);
            voxel_cells.push_back(cells[static_cast<std::size_t>(keyed[k].second)]);
            voxels.moments.emplace_back();
            colour_sums.push_back(Eigen::Vector3d::Zero());
        }
        const auto i = static_cast<std::size_t>(keyed[k].second);
        voxels.of_point[i] = static_cast<int>(keys.size() - 1);
        voxels.moments.back().Add(points[i]);
        if (!colours.empty()) {
            colour_sums.back() += Eigen::Vector3d(colours[i][0], colours[i][1], colours[i][2]);
        }
    }
    const std::size_t n = keys.size();
    voxels.centroid.resize(n);
    voxels.colour.resize(n);
    for (std::size_t v = 0; v < n; ++v) {
        voxels.centroid[v] = voxels.moments[v].Mean().cast<float>();
        voxels.colour[v] = (colour_sums[v] / (255.0 * voxels.moments[v].n)).cast<float>();
    }
    // 26-neighbourhoods, in (dx, dy, dz) order. KeyOf is linear in the cell (every coordinate
    // stays inside its field), so the keys of the column (dx, dy, -1..1) are three consecutive
    // integers, and as v's key grows so does each column's: one cursor per column walks the
    // sorted keys once.
    voxels.first.reserve(n + 1);
    std::array<std::size_t, 9> cursor{};
    for (std::size_t v = 0; v < n; ++v) {
        voxels.first.push_back(static_cast<std::uint32_t>(voxels.adjacent.size()));
        std::size_t column = 0;
        for (int dx = -1; dx <= 1; ++dx) {
            for (int dy = -1; dy <= 1; ++dy, ++column) {
                const std::uint64_t low =
                    KeyOf(voxel_cells[v] + Eigen::Vector3i(dx, dy, -1));  // then low + 1, + 2
                std::size_t& at = cursor[column];
                while (at < n && keys[at] < low) ++at;
                for (std::size_t k = at; k < n && keys[k] <= low + 2; ++k) {
                    if (dx == 0 && dy == 0 && keys[k] == low + 1) continue;  // v itself
                    voxels.adjacent.push_back(static_cast<int>(k));
                }
            }
        }
    }
    voxels.first.push_back(static_cast<std::uint32_t>(voxels.adjacent.size()));
    // Normals over each voxel and its neighbours; a degenerate neighbourhood faces the viewer.
    voxels.normal.resize(n);
    for (std::size_t v = 0; v < n; ++v) {
        Moments around = voxels.moments[v];
        for (std::uint32_t k = voxels.first[v]; k < voxels.first[v + 1]; ++k) {
            around.Add(voxels.moments[static_cast<std::size_t>(voxels.adjacent[k])]);
        }
        if (!around.Normal(viewpoint, &voxels.normal[v])) {
            const Eigen::Vector3f towards = viewpoint - voxels.centroid[v];
            voxels.normal[v] =
                towards.norm() > 0.0f ? towards.normalized() : Eigen::Vector3f::UnitZ();
        }
    }
    return voxels;
}

struct Centre {
    Eigen::Vector3f x;
    Eigen::Vector3f n;
    Eigen::Vector3f c;
};

class Grower {
  public:
    Grower(const Voxels& voxels, const ConvexParams& params)
        : voxels_(voxels),
          spatial_(params.spatial_importance / params.seed_resolution),
          normal_(params.normal_importance),
          colour_(params.colour_importance / std::sqrt(3.0f)),
          max_growth2_(kMaxGrowth * kMaxGrowth * params.seed_resolution * params.seed_resolution),
          best_distance_(voxels.size(), std::numeric_limits<float>::infinity()),
          best_centre_(voxels.size(), std::numeric_limits<int>::max()) {}

    float Distance(int v, const Centre& centre) const {
        const auto u = static_cast<std::size_t>(v);
        float d = spatial_ * (voxels_.centroid[u] - centre.x).norm() +
                  normal_ * (1.0f - voxels_.normal[u].dot(centre.n));
        if (colour_ > 0.0f) d += colour_ * (voxels_.colour[u] - centre.c).norm();
        return d;
    }

    // Grows the patches of `centres` from their `seeds` over the voxels not yet owned; each
    // voxel goes to the first patch that reaches it, in order of distance.
    //
    // The queue pops entries (distance, voxel, centre) in increasing order and a voxel goes to
    // its first popped entry, so an entry no smaller than one its voxel already has queued can
    // never decide anything: it is not queued (the same owners as queueing every entry, with a
    // fraction of the queue's work).
    void Grow(const std::vector<Centre>& centres, const std::vector<int>& seeds,
              std::size_t first_centre, std::vector<int>& owner) {
        using Entry = std::tuple<float, int, int>;  // distance, voxel, centre
        std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
        const auto push = [&](float distance, int v, int c) {
            const auto u = static_cast<std::size_t>(v);
            if (std::pair(distance, c) >= std::pair(best_distance_[u], best_centre_[u])) return;
            if (best_centre_[u] == std::numeric_limits<int>::max()) touched_.push_back(v);
            best_distance_[u] = distance;
            best_centre_[u] = c;
            queue.emplace(distance, v, c);
        };
        for (std::size_t c = first_centre; c < centres.size(); ++c) {
            const int seed = seeds[c];
            if (owner[static_cast<std::size_t>(seed)] < 0) {
                push(Distance(seed, centres[c]), seed, static_cast<int>(c));
            }
        }
        while (!queue.empty()) {
            const auto [distance, v, c] = queue.top();
            queue.pop();
            auto& own = owner[static_cast<std::size_t>(v)];
            if (own >= 0) continue;
            own = c;
            const Centre& centre = centres[static_cast<std::size_t>(c)];
            const auto u = static_cast<std::size_t>(v);
            for (std::uint32_t k = voxels_.first[u]; k < voxels_.first[u + 1]; ++k) {
                const int w = voxels_.adjacent[k];
                if (owner[static_cast<std::size_t>(w)] >= 0) continue;
                if ((voxels_.centroid[static_cast<std::size_t>(w)] - centre.x).squaredNorm() >
                    max_growth2_) {
                    continue;
                }
                push(Distance(w, centre), w, c);
            }
        }
        // Voxels left unowned (out of reach) start the next call afresh.
        for (const int v : touched_) {
            best_distance_[static_cast<std::size_t>(v)] = std::numeric_limits<float>::infinity();
            best_centre_[static_cast<std::size_t>(v)] = std::numeric_limits<int>::max();
        }
        touched_.clear();
    }

  private:
    const Voxels& voxels_;
    float spatial_;
    float normal_;
    float colour_;
    float max_growth2_;
    // Per voxel, the least entry queued in the running Grow call (infinity, INT_MAX: none),
    // and the voxels that have one.
    std::vector<float> best_distance_;
    std::vector<int> best_centre_;
    std::vector<int> touched_;
};

// One patch per voxel no seed reached, grown over the unowned voxels, in voxel order.
void CoverLeftovers(const Voxels& voxels, Grower& grower, std::vector<Centre>& centres,
                    std::vector<int>& seeds, std::vector<int>& owner) {
    for (std::size_t v = 0; v < voxels.size(); ++v) {
        if (owner[v] >= 0) continue;
        const std::size_t first = centres.size();
        centres.push_back({voxels.centroid[v], voxels.normal[v], voxels.colour[v]});
        seeds.push_back(static_cast<int>(v));
        grower.Grow(centres, seeds, first, owner);
    }
}

// Step 7: small segments hanging on the side of their best neighbour join it (members of a
// merged segment move to the neighbour's list; one pass, smallest first, against the
// neighbours as MergePatches left them).
void MergeHangingSegments(std::span<const Eigen::Vector3f> points, const PatchGraph& graph,
                          const std::vector<int>& segment, const Eigen::Vector4f& table,
                          const ConvexParams& params, std::vector<std::vector<int>>& members) {
    const std::size_t count = members.size();
    const Eigen::Vector3f n = table.head<3>();
    Eigen::Index axis = 0;
    n.cwiseAbs().minCoeff(&axis);
    const Eigen::Vector3f seed = Eigen::Vector3f::Unit(axis);
    const Eigen::Vector3f u = (seed - seed.dot(n) * n).normalized();
    const Eigen::Vector3f v = n.cross(u);
    std::map<std::pair<int, int>, int> contacts;
    for (const auto& edge : graph.edges) {
        const int a = segment[static_cast<std::size_t>(edge.a)];
        const int b = segment[static_cast<std::size_t>(edge.b)];
        if (a == b) continue;
        contacts[{a, b}] += edge.contacts;
        contacts[{b, a}] += edge.contacts;
    }
    std::vector<float> lowest(count, std::numeric_limits<float>::max());
    std::vector<std::vector<Eigen::Vector2f>> projected(count);
    for (std::size_t s = 0; s < count; ++s) {
        for (int i : members[s]) {
            const auto& p = points[static_cast<std::size_t>(i)];
            lowest[s] = std::min(lowest[s], n.dot(p) + table.w());
            projected[s].emplace_back(u.dot(p), v.dot(p));
        }
    }
    std::vector<std::vector<Eigen::Vector2f>> hulls(count);
    std::vector<int> order(count);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return members[static_cast<std::size_t>(a)].size() <
               members[static_cast<std::size_t>(b)].size();
    });
    std::vector<int> into(count, -1);
    for (const int s : order) {
        const auto su = static_cast<std::size_t>(s);
        if (members[su].empty() || lowest[su] <= params.hang_height) continue;
        int best = -1;
        int best_contacts = 0;
        for (auto it = contacts.lower_bound({s, -1}); it != contacts.end() && it->first.first == s;
             ++it) {
            if (it->second > best_contacts) {
                best_contacts = it->second;
                best = it->first.second;
            }
        }
        if (best < 0) continue;
        int target = best;
        while (into[static_cast<std::size_t>(target)] >= 0)
            target = into[static_cast<std::size_t>(target)];
        if (target == s) continue;
        const auto bu = static_cast<std::size_t>(best);
        if (static_cast<float>(members[su].size()) >=
            params.hang_ratio * static_cast<float>(projected[bu].size())) {
            continue;
        }
        if (hulls[bu].empty()) hulls[bu] = internal::ConvexHull(projected[bu]);
        std::size_t over = 0;
        for (const auto& q : projected[su]) over += internal::InsideConvex(hulls[bu], q) ? 1u : 0u;
        if (2 * over >= projected[su].size()) continue;
        into[su] = target;
        auto& to = members[static_cast<std::size_t>(target)];
        to.insert(to.end(), members[su].begin(), members[su].end());
        members[su].clear();
    }
    for (auto& m : members) std::sort(m.begin(), m.end());
}

}  // namespace

void ConvexParams::Validate() const {
    Require(Positive(voxel_resolution) && voxel_resolution >= 1e-4f,
            "voxel_resolution must be at least 0.0001 m, got " + std::to_string(voxel_resolution));
    Require(Positive(seed_resolution) && seed_resolution >= voxel_resolution,
            "seed_resolution must be at least voxel_resolution, got " +
                std::to_string(seed_resolution));
    Require(std::isfinite(spatial_importance) && std::isfinite(normal_importance) &&
                std::isfinite(colour_importance) && spatial_importance >= 0.0f &&
                normal_importance >= 0.0f && colour_importance >= 0.0f &&
                spatial_importance + normal_importance + colour_importance > 0.0f,
            "the importances must be non-negative and not all zero");
    Require(
        refinement_iterations >= 0 && refinement_iterations <= 100,
        "refinement_iterations must be in 0..100, got " + std::to_string(refinement_iterations));
    Require(std::isfinite(concavity_tolerance_deg) && concavity_tolerance_deg >= 0.0f &&
                concavity_tolerance_deg <= 180.0f,
            "concavity_tolerance_deg must be in [0, 180], got " +
                std::to_string(concavity_tolerance_deg));
    Require(std::isfinite(step_tolerance) && step_tolerance >= 0.0f,
            "step_tolerance must be non-negative, got " + std::to_string(step_tolerance));
    Require(std::isfinite(colour_threshold) && colour_threshold >= 0.0f,
            "colour_threshold must be non-negative, got " + std::to_string(colour_threshold));
    Require(std::isfinite(colour_flat_deg) && colour_flat_deg >= 0.0f && colour_flat_deg <= 180.0f,
            "colour_flat_deg must be in [0, 180], got " + std::to_string(colour_flat_deg));
    Require(min_segment_points >= 0,
            "min_segment_points must be non-negative, got " + std::to_string(min_segment_points));
}

std::string ConnectionName(Connection c) {
    switch (c) {
        case Connection::kConvex:
            return "convex";
        case Connection::kFlatConcave:
            return "flat-concave";
        case Connection::kConcave:
            return "concave";
        case Connection::kSingular:
            return "singular";
        case Connection::kStep:
            return "step";
        case Connection::kColour:
            return "colour";
    }
    return "?";
}

PatchGraph BuildPatchGraph(std::span<const Eigen::Vector3f> points,
                           std::span<const std::array<std::uint8_t, 3>> colours,
                           const Eigen::Vector3f& viewpoint, const ConvexParams& params) {
    params.Validate();
    if (!colours.empty() && colours.size() != points.size()) {
        throw InvalidArgument("convex segmentation: " + std::to_string(colours.size()) +
                              " colours for " + std::to_string(points.size()) + " points");
    }
    PatchGraph graph;
    if (points.empty()) return graph;
    const Voxels voxels = MakeVoxels(points, colours, viewpoint, params.voxel_resolution);
    Grower grower(voxels, params);

    // Seeds: in each seed cell, the voxel nearest the mean of the cell's voxels.
    std::vector<Centre> centres;
    std::vector<int> seeds;
    {
        std::vector<std::pair<std::uint64_t, int>> keyed(voxels.size());
        for (std::size_t v = 0; v < voxels.size(); ++v) {
            keyed[v] = {KeyOf(CellOf(voxels.centroid[v], params.seed_resolution)),
                        static_cast<int>(v)};
        }
        std::sort(keyed.begin(), keyed.end());
        for (std::size_t begin = 0; begin < keyed.size();) {
            std::size_t end = begin;
            Eigen::Vector3f mean = Eigen::Vector3f::Zero();
            while (end < keyed.size() && keyed[end].first == keyed[begin].first) {
                mean += voxels.centroid[static_cast<std::size_t>(keyed[end].second)];
                ++end;
            }
            if (end - begin >= static_cast<std::size_t>(kMinSeedVoxels)) {
                mean /= static_cast<float>(end - begin);
                int best = keyed[begin].second;
                float best_d = std::numeric_limits<float>::max();
                for (std::size_t k = begin; k < end; ++k) {
                    const int v = keyed[k].second;
                    const float d =
                        (voxels.centroid[static_cast<std::size_t>(v)] - mean).squaredNorm();
                    if (d < best_d) {
                        best_d = d;
                        best = v;
                    }
                }
                const auto b = static_cast<std::size_t>(best);
                centres.push_back({voxels.centroid[b], voxels.normal[b], voxels.colour[b]});
                seeds.push_back(best);
            }
            begin = end;
        }
    }

    std::vector<int> owner;
    for (int round = 0; round <= params.refinement_iterations; ++round) {
        owner.assign(voxels.size(), -1);
        grower.Grow(centres, seeds, 0, owner);
        CoverLeftovers(voxels, grower, centres, seeds, owner);
        if (round == params.refinement_iterations) break;
        // Re-centre: each patch's mean position, normal and colour; its seed the member voxel
        // nearest that mean. Patches left without voxels disappear.
        std::vector<Moments> moments(centres.size());
        std::vector<Eigen::Vector3d> colour(centres.size(), Eigen::Vector3d::Zero());
        std::vector<Eigen::Vector3f> normal_sum(centres.size(), Eigen::Vector3f::Zero());
        for (std::size_t v = 0; v < voxels.size(); ++v) {
            const auto c = static_cast<std::size_t>(owner[v]);
            moments[c].Add(voxels.moments[v]);
            colour[c] += voxels.colour[v].cast<double>() * voxels.moments[v].n;
            normal_sum[c] += voxels.normal[v];
        }
        std::vector<Centre> next;
        std::vector<int> next_seeds;
        std::vector<int> renumber(centres.size(), -1);
        for (std::size_t c = 0; c < centres.size(); ++c) {
            if (moments[c].n == 0.0) continue;
            Centre centre;
            centre.x = moments[c].Mean().cast<float>();
            centre.c = (colour[c] / moments[c].n).cast<float>();
            if (!moments[c].Normal(viewpoint, &centre.n)) centre.n = normal_sum[c].normalized();
            renumber[c] = static_cast<int>(next.size());
            next.push_back(centre);
            next_seeds.push_back(-1);
        }
        std::vector<float> best(next.size(), std::numeric_limits<float>::max());
        for (std::size_t v = 0; v < voxels.size(); ++v) {
            const auto c = static_cast<std::size_t>(renumber[static_cast<std::size_t>(owner[v])]);
            const float d = (voxels.centroid[v] - next[c].x).squaredNorm();
            if (d < best[c]) {
                best[c] = d;
                next_seeds[c] = static_cast<int>(v);
            }
        }
        centres = std::move(next);
        seeds = std::move(next_seeds);
    }

    // Patches, numbered in order of their first voxel; features over their points.
    std::vector<int> renumber(centres.size(), -1);
    std::vector<Moments> moments;
    std::vector<Eigen::Vector3d> colour;
    std::vector<Eigen::Vector3f> normal_sum;
    for (std::size_t v = 0; v < voxels.size(); ++v) {
        auto& r = renumber[static_cast<std::size_t>(owner[v])];
        if (r < 0) {
            r = static_cast<int>(moments.size());
            moments.emplace_back();
            colour.push_back(Eigen::Vector3d::Zero());
            normal_sum.push_back(Eigen::Vector3f::Zero());
        }
        owner[v] = r;
        const auto p = static_cast<std::size_t>(r);
        moments[p].Add(voxels.moments[v]);
        colour[p] += voxels.colour[v].cast<double>() * voxels.moments[v].n;
        normal_sum[p] += voxels.normal[v];
    }
    graph.patches.resize(moments.size());
    for (std::size_t p = 0; p < moments.size(); ++p) {
        Patch& patch = graph.patches[p];
        patch.centroid = moments[p].Mean().cast<float>();
        patch.colour = (colour[p] / moments[p].n).cast<float>();
        patch.points = static_cast<int>(moments[p].n);
        if (!moments[p].Normal(viewpoint, &patch.normal)) {
            patch.normal = normal_sum[p].normalized();
        }
    }
    graph.patch_of_point.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        graph.patch_of_point[i] = owner[static_cast<std::size_t>(voxels.of_point[i])];
    }
    std::vector<std::pair<int, int>> pairs;
    for (std::size_t v = 0; v < voxels.size(); ++v) {
        for (std::uint32_t k = voxels.first[v]; k < voxels.first[v + 1]; ++k) {
            const auto w = static_cast<std::size_t>(voxels.adjacent[k]);
            if (w <= v || owner[w] == owner[v]) continue;
            pairs.emplace_back(std::min(owner[v], owner[w]), std::max(owner[v], owner[w]));
        }
    }
    std::sort(pairs.begin(), pairs.end());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        if (k > 0 && pairs[k] == pairs[k - 1]) {
            ++graph.edges.back().contacts;
        } else {
            graph.edges.push_back({pairs[k].first, pairs[k].second, 1});
        }
    }
    return graph;
}

Connection ClassifyConnection(const Patch& a, const Patch& b, const ConvexParams& params) {
    const Eigen::Vector3f offset = a.centroid - b.centroid;
    const float length = offset.norm();
    if (!(length > 1e-9f)) return Connection::kConvex;
    const Eigen::Vector3f d = offset / length;
    const float cos_beta = std::clamp(a.normal.dot(b.normal), -1.0f, 1.0f);
    const float beta = static_cast<float>(std::acos(cos_beta) * 180.0 / kPi);
    const Eigen::Vector3f line = a.normal.cross(b.normal);
    const float sin_beta = line.norm();
    if (params.sanity_criterion && sin_beta > 1e-6f) {
        const float cos_theta = std::min(1.0f, std::abs(d.dot(line / sin_beta)));
        const float theta = static_cast<float>(std::acos(cos_theta) * 180.0 / kPi);
        const float threshold = 60.0f / (1.0f + std::exp(-0.25f * (beta - 25.0f)));
        if (theta < threshold) return Connection::kSingular;
    }
    if (params.step_criterion) {
        // Two patches on one smooth surface are offset along their normals by at most what
        // their normals' difference allows over a patch's size.
        const float expected = sin_beta * params.seed_resolution;
        const float along =
            std::min(std::abs(offset.dot(a.normal)), std::abs(offset.dot(b.normal)));
        if (along > expected + params.step_tolerance * params.voxel_resolution) {
            return Connection::kStep;
        }
    }
    const bool convex = a.normal.dot(d) - b.normal.dot(d) > 0.0f;
    if (!convex && beta >= params.concavity_tolerance_deg) return Connection::kConcave;
    if (params.colour_threshold > 0.0f && beta < params.colour_flat_deg &&
        (a.colour - b.colour).norm() > params.colour_threshold) {
        return Connection::kColour;
    }
    return convex ? Connection::kConvex : Connection::kFlatConcave;
}

std::vector<int> MergePatches(const PatchGraph& graph, const ConvexParams& params) {
    params.Validate();
    const std::size_t n = graph.patches.size();
    DisjointSets sets(n);
    for (const auto& edge : graph.edges) {
        if (Joins(ClassifyConnection(graph.patches[static_cast<std::size_t>(edge.a)],
                                     graph.patches[static_cast<std::size_t>(edge.b)], params))) {
            sets.Union(edge.a, edge.b);
        }
    }
    // Small segments into the neighbour they share the most contacts with (ties: the larger,
    // then the lower root), smallest first; repeated until none is left that has a neighbour.
    for (;;) {
        std::vector<int> size(n, 0);
        for (std::size_t p = 0; p < n; ++p) {
            size[static_cast<std::size_t>(sets.Find(static_cast<int>(p)))] +=
                graph.patches[p].points;
        }
        std::vector<std::tuple<int, int, int>> links;  // small root, other root, contacts
        for (const auto& edge : graph.edges) {
            const int ra = sets.Find(edge.a);
            const int rb = sets.Find(edge.b);
            if (ra == rb) continue;
            if (size[static_cast<std::size_t>(ra)] < params.min_segment_points) {
                links.emplace_back(ra, rb, edge.contacts);
            }
            if (size[static_cast<std::size_t>(rb)] < params.min_segment_points) {
                links.emplace_back(rb, ra, edge.contacts);
            }
        }
        if (links.empty()) break;
        std::sort(links.begin(), links.end());
        // The smallest small segment with a neighbour, and its best neighbour.
        int small = -1;
        for (const auto& [s, o, c] : links) {
            if (small < 0 ||
                size[static_cast<std::size_t>(s)] < size[static_cast<std::size_t>(small)]) {
                small = s;
            }
        }
        std::vector<std::pair<int, int>> contacts;  // neighbour root, contacts
        for (const auto& [s, o, c] : links) {
            if (s != small) continue;
            if (!contacts.empty() && contacts.back().first == o) {
                contacts.back().second += c;
            } else {
                contacts.emplace_back(o, c);
            }
        }
        // links are sorted by (s, o), so one entry per neighbour after folding equal ones.
        std::sort(contacts.begin(), contacts.end());
        std::vector<std::pair<int, int>> folded;
        for (const auto& [o, c] : contacts) {
            if (!folded.empty() && folded.back().first == o) {
                folded.back().second += c;
            } else {
                folded.emplace_back(o, c);
            }
        }
        auto best = folded.front();
        for (const auto& candidate : folded) {
            const auto key = [&](const std::pair<int, int>& x) {
                return std::tuple(x.second, size[static_cast<std::size_t>(x.first)], -x.first);
            };
            if (key(candidate) > key(best)) best = candidate;
        }
        sets.Union(small, best.first);
    }
    std::vector<int> segment(n, -1);
    std::vector<int> of_root(n, -1);
    int count = 0;
    for (std::size_t p = 0; p < n; ++p) {
        auto& s = of_root[static_cast<std::size_t>(sets.Find(static_cast<int>(p)))];
        if (s < 0) s = count++;
        segment[p] = s;
    }
    return segment;
}

std::vector<std::vector<int>> ConvexSegments(std::span<const Eigen::Vector3f> points,
                                             std::span<const std::array<std::uint8_t, 3>> colours,
                                             const Eigen::Vector3f& viewpoint,
                                             const ConvexParams& params, int min_size, int max_size,
                                             const std::optional<Eigen::Vector4f>& table) {
    Require(params.hang_height >= 0.0f && std::isfinite(params.hang_height) &&
                params.hang_ratio >= 0.0f && std::isfinite(params.hang_ratio),
            "hang_height and hang_ratio must be non-negative");
    const PatchGraph graph = BuildPatchGraph(points, colours, viewpoint, params);
    const std::vector<int> segment = MergePatches(graph, params);
    const int count = segment.empty() ? 0 : *std::max_element(segment.begin(), segment.end()) + 1;
    std::vector<std::vector<int>> members(static_cast<std::size_t>(count));
    for (std::size_t i = 0; i < points.size(); ++i) {
        const auto p = static_cast<std::size_t>(graph.patch_of_point[i]);
        members[static_cast<std::size_t>(segment[p])].push_back(static_cast<int>(i));
    }
    if (table && params.hang_ratio > 0.0f && count > 1) {
        MergeHangingSegments(points, graph, segment, *table, params, members);
    }
    std::vector<std::vector<int>> segments;
    for (auto& m : members) {
        const auto size = static_cast<std::int64_t>(m.size());
        if (size == 0 || size < min_size || size > max_size) continue;
        segments.push_back(std::move(m));
    }
    std::sort(segments.begin(), segments.end(), [](const auto& a, const auto& b) {
        return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
    });
    return segments;
}

}  // namespace oe3d::scene
