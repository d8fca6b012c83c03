// ESF (esf.h): against a literal transcription of PCL 1.13's computeESF / lci / voxelize9
// (pcl/features/impl/esf.hpp) fed the same triplets, plus the properties the contract promises:
// seeded determinism, invariance to point order, bins summing to 1, clear errors on
// degenerate views.
#include "oe3d/features/esf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <span>
#include <thread>
#include <tuple>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"
#include "oe3d/io/cloud_file.h"
#include "test_clouds.h"
#include "test_data.h"

namespace oe3d::features {
namespace {

using Points = std::vector<Eigen::Vector3f>;

double L1(const Vector& a, const Vector& b) { return (a - b).cwiseAbs().sum(); }

void ExpectHistogram(const Vector& h) {
    ASSERT_EQ(h.size(), kEsfBins);
    EXPECT_TRUE(h.allFinite());
    EXPECT_GE(h.minCoeff(), 0.0f);
    EXPECT_NEAR(h.cast<double>().sum(), 1.0, 1e-5);
}

// Mass of histogram `index` (0..9, PCL's order: A3 in/out/mixed, D3 in/out/mixed, D2
// in/out/mixed, D2 ratio).
double Mass(const Vector& h, int index) {
    return h.segment(index * kEsfBinsPerHistogram, kEsfBinsPerHistogram).cast<double>().sum();
}

// ---- A literal transcription of PCL's computeESF, with PCL's int lut_[64][64][64], its
// 27-voxel marking, its lci walk and std::acos; only the random source (our Rng, drawn as
// Esf draws) and the scaling (Esf's canonical order, double) are Esf's, as documented.
struct PclTranscription {
    static constexpr int G = 64, H = 32, B = 64;
    std::vector<int> lut = std::vector<int>(G * G * G, 0);
    int& Lut(int x, int y, int z) { return lut[std::size_t((x * G + y) * G + z)]; }

    static int CellOf(float v) {
        return v < 0.0 ? static_cast<int>(std::floor(v) + H)
                       : static_cast<int>(std::ceil(v) + H - 1);
    }

    int Lci(int x1, int y1, int z1, int x2, int y2, int z2, float& ratio, int& incnt,
            int& pointcount) {
        int voxelcount = 0, voxel_in = 0;
        int act[3] = {x1, y1, z1};
        int dx = x2 - x1, dy = y2 - y1, dz = z2 - z1;
        int x_inc = dx < 0 ? -1 : 1, y_inc = dy < 0 ? -1 : 1, z_inc = dz < 0 ? -1 : 1;
        int l = std::abs(dx), m = std::abs(dy), n = std::abs(dz);
        int dx2 = 2 * l, dy2 = 2 * m, dz2 = 2 * n;
        if ((l >= m) & (l >= n)) {
            int err_1 = dy2 - l, err_2 = dz2 - l;
            for (int i = 1; i < l; i++) {
                voxelcount++;
                voxel_in += static_cast<int>(Lut(act[0], act[1], act[2]) == 1);
                if (err_1 > 0) {
                    act[1] += y_inc;
                    err_1 -= dx2;
                }
                if (err_2 > 0) {
                    act[2] += z_inc;
                    err_2 -= dx2;
                }
                err_1 += dy2;
                err_2 += dz2;
                act[0] += x_inc;
            }
        } else if ((m >= l) & (m >= n)) {
            int err_1 = dx2 - m, err_2 = dz2 - m;
            for (int i = 1; i < m; i++) {
                voxelcount++;
                voxel_in += static_cast<int>(Lut(act[0], act[1], act[2]) == 1);
                if (err_1 > 0) {
                    act[0] += x_inc;
                    err_1 -= dy2;
                }
                if (err_2 > 0) {
                    act[2] += z_inc;
                    err_2 -= dy2;
                }
                err_1 += dx2;
                err_2 += dz2;
                act[1] += y_inc;
            }
        } else {
            int err_1 = dy2 - n, err_2 = dx2 - n;
            for (int i = 1; i < n; i++) {
                voxelcount++;
                voxel_in += static_cast<int>(Lut(act[0], act[1], act[2]) == 1);
                if (err_1 > 0) {
                    act[1] += y_inc;
                    err_1 -= dz2;
                }
                if (err_2 > 0) {
                    act[0] += x_inc;
                    err_2 -= dz2;
                }
                err_1 += dy2;
                err_2 += dx2;
                act[2] += z_inc;
            }
        }
        voxelcount++;
        voxel_in += static_cast<int>(Lut(act[0], act[1], act[2]) == 1);
        incnt = voxel_in;
        pointcount = voxelcount;
        if (voxel_in >= voxelcount - 1) return 0;
        if (voxel_in <= 7) return 1;
        ratio = static_cast<float>(voxel_in) / static_cast<float>(voxelcount);
        return 2;
    }

    std::vector<double> Compute(Points input, int samples, std::uint64_t seed) {
        std::sort(input.begin(), input.end(), [](const auto& a, const auto& b) {
            return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
        });
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (const auto& p : input) centroid += p.cast<double>();
        centroid /= double(input.size());
        double radius = 0;
        for (const auto& p : input) radius = std::max(radius, (p.cast<double>() - centroid).norm());
        std::vector<Eigen::Vector3f> pc;
        for (const auto& p : input)
            pc.push_back(((p.cast<double>() - centroid) * (H / radius)).cast<float>());
        for (const auto& p : pc) {  // voxelize9
            const int xx = CellOf(p.x()), yy = CellOf(p.y()), zz = CellOf(p.z());
            for (int x = -1; x < 2; x++)
                for (int y = -1; y < 2; y++)
                    for (int z = -1; z < 2; z++) {
                        const int xi = xx + x, yi = yy + y, zi = zz + z;
                        if (!(yi >= G || xi >= G || zi >= G || yi < 0 || xi < 0 || zi < 0))
                            Lut(xi, yi, zi) = 1;
                    }
        }
        std::vector<double> h_in(B), h_out(B), h_mix(B), h_ratio(B), a3_in(B), a3_out(B), a3_mix(B),
            d3_in(B), d3_out(B), d3_mix(B);
        std::vector<double> d2v, d3v, wt_d3;
        std::vector<int> wt_d2;
        const double pih = std::numbers::pi / 2;
        Rng rng(seed);
        const std::uint64_t n = pc.size();
        for (int sample = 0; sample < samples;) {
            const auto i1 = rng.Below(n), i2 = rng.Below(n), i3 = rng.Below(n);
            if (i1 == i2 || i1 == i3 || i2 == i3) continue;
            const Eigen::Vector3d p1 = pc[i1].cast<double>(), p2 = pc[i2].cast<double>(),
                                  p3 = pc[i3].cast<double>();
            Eigen::Vector3d v21 = p2 - p1, v31 = p3 - p1, v23 = p2 - p3;
            const double a = v21.norm(), b = v31.norm(), c = v23.norm(), s = (a + b + c) * 0.5;
            if (s * (s - a) * (s - b) * (s - c) <= 0.001) continue;
            v21.normalize();
            v31.normalize();
            v23.normalize();
            auto th = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
                return int(
                    std::round(std::acos(std::min(1.0, std::abs(u.dot(v)))) / pih * (B - 1)));
            };
            const int th1 = th(v21, v31), th2 = th(v23, v31), th3 = th(v23, v21);
            d2v.insert(d2v.end(), {a, b, c});
            int vxlcnt_sum = 0, p_cnt = 0, vxlcnt = 0, pcnt[3];
            float ratio = 0;
            const std::uint64_t ends[3][2] = {{i1, i2}, {i1, i3}, {i2, i3}};
            for (int k = 0; k < 3; ++k) {
                const auto& s0 = pc[ends[k][0]];
                const auto& s1 = pc[ends[k][1]];
                wt_d2.push_back(
                    Lci(std::min(CellOf(s0.x()), G - 1), std::min(CellOf(s0.y()), G - 1),
                        std::min(CellOf(s0.z()), G - 1), std::min(CellOf(s1.x()), G - 1),
                        std::min(CellOf(s1.y()), G - 1), std::min(CellOf(s1.z()), G - 1), ratio,
                        vxlcnt, pcnt[k]));
                if (wt_d2.back() == 2) h_ratio[std::size_t(std::round(ratio * (B - 1)))]++;
                vxlcnt_sum += vxlcnt;
                p_cnt += pcnt[k];
            }
            d3v.push_back(std::sqrt(std::sqrt(s * (s - a) * (s - b) * (s - c))));
            std::vector<double>* a3 = &a3_mix;
            if (vxlcnt_sum <= 21) {
                wt_d3.push_back(0);
                a3 = &a3_out;
            } else if (p_cnt - vxlcnt_sum < 4) {
                wt_d3.push_back(1);
                a3 = &a3_in;
            } else {
                wt_d3.push_back(double(vxlcnt_sum) / double(p_cnt));
            }
            (*a3)[std::size_t(th1)] += pcnt[2] / 32.0;
            (*a3)[std::size_t(th2)] += pcnt[0] / 32.0;
            (*a3)[std::size_t(th3)] += pcnt[1] / 32.0;
            ++sample;
        }
        const double maxd2 = *std::max_element(d2v.begin(), d2v.end());
        const double maxd3 = *std::max_element(d3v.begin(), d3v.end());
        for (std::size_t i = 0; i < d3v.size(); ++i) {
            const auto index = std::size_t(std::round(d3v[i] / maxd3 * (B - 1)));
            (wt_d3[i] >= 0.999 ? d3_in : wt_d3[i] <= 0.001 ? d3_out : d3_mix)[index]++;
        }
        for (std::size_t i = 0; i < d2v.size(); ++i) {
            const auto index = std::size_t(std::round(d2v[i] / maxd2 * (B - 1)));
            (wt_d2[i] == 0 ? h_in : wt_d2[i] == 1 ? h_out : h_mix)[index]++;
        }
        const double weights[10] = {0.5, 0.5, 0.5, 0.5, 0.5, 1.0, 1.0, 2.0, 2.0, 2.0};
        std::vector<double> hist;
        for (double v : a3_in) hist.push_back(v * weights[0]);
        for (double v : a3_out) hist.push_back(v * weights[1]);
        for (double v : a3_mix) hist.push_back(v * weights[2]);
        for (double v : d3_in) hist.push_back(v * weights[3]);
        for (double v : d3_out) hist.push_back(v * weights[4]);
        for (double v : d3_mix) hist.push_back(v * weights[5]);
        for (double v : h_in) hist.push_back(v * 0.5 * weights[6]);
        for (double v : h_out) hist.push_back(v * weights[7]);
        for (double v : h_mix) hist.push_back(v * weights[8]);
        for (double v : h_ratio) hist.push_back(v * 0.5 * weights[9]);
        double sum = 0;
        for (double v : hist) sum += v;
        for (double& v : hist) v /= sum;
        return hist;
    }
};

Points Shuffled(Points points, std::uint64_t seed) {
    Rng rng(seed);
    rng.Shuffle(std::span<Eigen::Vector3f>(points));
    return points;
}

Points Sphere(std::size_t n, std::uint64_t seed) {
    return testing::RandomSphere(n, 0.07f, {0.05f, -0.02f, 0.8f}, seed);
}

TEST(Esf, MatchesALiteralTranscriptionOfPcl) {
    std::vector<Points> clouds = {Sphere(3000, 1), testing::RandomBox(2000, 0.2f, 2)};
    // A half-open cup: lines across the opening are mixed or out.
    Points cup;
    for (const auto& p : Sphere(4000, 3)) {
        if (p.z() > 0.79f) cup.push_back(p);
    }
    clouds.push_back(cup);
    if (const auto path = oe3d::testing::FindData("fixtures/objects/milk_color.pcd")) {
        clouds.push_back(io::LoadCloud(*path).points);
    }
    for (std::size_t i = 0; i < clouds.size(); ++i) {
        const Vector ours = Esf(clouds[i], EsfParams{5000, 64, 7});
        PclTranscription pcl;
        const std::vector<double> theirs = pcl.Compute(clouds[i], 5000, 7);
        double worst = 0;
        for (int b = 0; b < kEsfBins; ++b) {
            worst = std::max(worst, std::abs(double(ours(b)) - theirs[std::size_t(b)]));
        }
        EXPECT_LT(worst, 1e-6) << "cloud " << i;
    }
}

TEST(Esf, BinsAreAHistogram) {
    for (const int grid : {64, 32, 8, 128}) {
        const Vector h = Esf(Sphere(2000, 4), EsfParams{3000, grid, 1});
        ExpectHistogram(h);
    }
}

TEST(Esf, SameSeedSameBinsBitForBit) {
    const Points points = Sphere(2500, 5);
    const Vector a = Esf(points, EsfParams{});
    const Vector b = Esf(points, EsfParams{});
    EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * kEsfBins), 0);
    const Vector c = Esf(points, EsfParams{20000, 64, 2});
    EXPECT_GT(L1(a, c), 0.0);
}

TEST(Esf, PointOrderDoesNotMatter) {
    // Exact: the points are sorted into a canonical order before sampling.
    const Points points = testing::RandomBox(3000, 0.3f, 6);
    const Vector a = Esf(points, EsfParams{});
    const Vector b = Esf(Shuffled(points, 9), EsfParams{});
    EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * kEsfBins), 0);
}

TEST(Esf, InvariantToScaleAndCloseUnderTranslation) {
    const Points points = Sphere(3000, 7);
    const Vector base = Esf(points, EsfParams{});
    Points doubled, moved;
    for (const auto& p : points) {
        doubled.push_back(p * 2.0f);  // exact in float: the same scaled cloud, the same bins
        moved.push_back(p + Eigen::Vector3f(0.31f, -1.7f, 0.4f));
    }
    const Vector twice = Esf(doubled, EsfParams{});
    EXPECT_EQ(std::memcmp(base.data(), twice.data(), sizeof(float) * kEsfBins), 0);
    // A translation changes the float rounding (a few voxels, the point order), not the shape:
    // much closer than two seeds of the same view.
    const double seeds = L1(base, Esf(points, EsfParams{20000, 64, 99}));
    EXPECT_LT(L1(base, Esf(moved, EsfParams{})), 1.5 * seeds);
}

TEST(Esf, SolidShapesHaveOnlyInsideLines) {
    // A filled cube of points: every voxel of the hull is occupied, so every line is "in" (no
    // D2 out, mixed or ratio) and no triangle is mixed; PCL's rule still calls the smallest
    // triangles (their lines cross at most 21 voxels) "out".
    Points solid;
    for (int x = 0; x < 40; ++x)
        for (int y = 0; y < 40; ++y)
            for (int z = 0; z < 40; ++z)
                solid.emplace_back(float(x) * 0.01f, float(y) * 0.01f, float(z) * 0.01f);
    const Vector h = Esf(solid, EsfParams{5000, 64, 1});
    ExpectHistogram(h);
    for (const int out_or_mixed : {2, 5, 7, 8, 9}) EXPECT_EQ(Mass(h, out_or_mixed), 0.0);
    EXPECT_LT(Mass(h, 1), 0.01 * Mass(h, 0));
    EXPECT_LT(Mass(h, 4), 0.01 * Mass(h, 3));
    EXPECT_GT(Mass(h, 6), 0.0);
}

TEST(Esf, LinesBetweenTwoDistantBlobsAreOutside) {
    Points blobs = testing::RandomSphere(1500, 0.01f, {0, 0, 0}, 8);
    for (const auto& p : testing::RandomSphere(1500, 0.01f, {1, 0, 0}, 9)) blobs.push_back(p);
    const Vector h = Esf(blobs, EsfParams{5000, 64, 1});
    ExpectHistogram(h);
    // About half the pairs join the two blobs: D2 out, at the far end of the D2 range.
    const Vector d2_out = h.segment(7 * kEsfBinsPerHistogram, kEsfBinsPerHistogram);
    EXPECT_GT(d2_out.tail(8).sum(), 0.9 * d2_out.sum());
    EXPECT_GT(Mass(h, 7), 3 * Mass(h, 8));
}

TEST(Esf, DegenerateViewsAreInvalidInput) {
    const EsfParams params;
    EXPECT_THROW(Esf(Points{}, params), InvalidInput);
    EXPECT_THROW(Esf(Points(50, Eigen::Vector3f(1, 2, 3)), params), InvalidInput);
    Points two(30, Eigen::Vector3f(0, 0, 0));
    two.resize(60, Eigen::Vector3f(0.1f, 0, 0));
    EXPECT_THROW(Esf(two, params), InvalidInput);
    Points line;
    for (int i = 0; i < 100; ++i)
        line.emplace_back(float(i) * 0.01f, float(i) * 0.02f, -float(i) * 0.01f);
    try {
        Esf(line, params);
        ADD_FAILURE() << "collinear points gave bins";
    } catch (const InvalidInput& error) {
        EXPECT_NE(std::string(error.what()).find("collinear"), std::string::npos) << error.what();
    }
    Points with_nan = Sphere(100, 10);
    with_nan[17].y() = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(Esf(with_nan, params), InvalidInput);
    // Three distinct points (duplicated) are a triangle: valid, finite.
    Points triangle;
    for (int i = 0; i < 5; ++i) {
        triangle.insert(triangle.end(), {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}});
    }
    ExpectHistogram(Esf(triangle, params));
}

// Near-degenerate views: distinct points a float step apart far from the origin, or a tight
// cluster with one outlier (almost every point in one voxel), give a histogram or a clear
// InvalidInput, never NaN bins.
TEST(Esf, NearDegenerateViewsGiveAHistogramOrInvalidInputNeverNan) {
    const EsfParams params{2000, 64, 1};
    const auto check = [&](const Points& points, const char* what) {
        try {
            ExpectHistogram(Esf(points, params));
        } catch (const InvalidInput& error) {
            EXPECT_FALSE(std::string(error.what()).empty()) << what;
        }
    };
    // Three distinct points 1e-4 apart at 1 km (float spacing there is 6e-5), each repeated.
    Points far;
    for (int i = 0; i < 20; ++i) {
        far.insert(far.end(), {{1000.0f, 1000.0f, 1000.0f},
                               {1000.0001f, 1000.0f, 1000.0f},
                               {1000.0f, 1000.0001f, 1000.0f}});
    }
    check(far, "three points a float step apart at 1 km");
    // Three distinct points a few float steps apart near the origin (denormal-free).
    Points tiny;
    for (int i = 0; i < 10; ++i) {
        tiny.insert(tiny.end(), {{0, 0, 0}, {1e-30f, 0, 0}, {0, 1e-30f, 0}});
    }
    check(tiny, "a triangle of side 1e-30");
    // 500 points in a 1 mm cluster and one 1 m away: the cluster is one voxel of the grid.
    Points cluster;
    Rng rng(4);
    for (int i = 0; i < 500; ++i) {
        cluster.emplace_back(static_cast<float>(rng.Uniform() * 1e-3),
                             static_cast<float>(rng.Uniform() * 1e-3),
                             static_cast<float>(rng.Uniform() * 1e-3));
    }
    cluster.emplace_back(1.0f, 0.0f, 0.0f);
    check(cluster, "a cluster in one voxel and one far point");
}

TEST(Esf, OneTripletIsAHistogramToo) { ExpectHistogram(Esf(Sphere(50, 12), EsfParams{1, 64, 3})); }

TEST(Esf, ConcurrentCallsGiveTheSequentialBins) {
    // Each thread keeps its own scratch: four threads at once, each on its own view and seed,
    // give what one thread gives.
    std::vector<Points> clouds;
    std::vector<Vector> sequential;
    for (int t = 0; t < 4; ++t) {
        clouds.push_back(Sphere(1500 + 300 * std::size_t(t), 20 + std::uint64_t(t)));
        sequential.push_back(Esf(clouds.back(), EsfParams{4000, 64, std::uint64_t(t)}));
    }
    std::vector<Vector> parallel(4);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
        threads.emplace_back([&, t] {
            for (int repeat = 0; repeat < 3; ++repeat) {
                parallel[std::size_t(t)] =
                    Esf(clouds[std::size_t(t)], EsfParams{4000, 64, std::uint64_t(t)});
            }
        });
    }
    for (auto& thread : threads) thread.join();
    for (std::size_t t = 0; t < 4; ++t) {
        EXPECT_EQ(std::memcmp(parallel[t].data(), sequential[t].data(), sizeof(float) * kEsfBins),
                  0)
            << t;
    }
}

TEST(Esf, RejectsParametersThatCannotWork) {
    const Points points = Sphere(100, 11);
    for (const EsfParams bad :
         {EsfParams{0, 64, 1}, EsfParams{-5, 64, 1}, EsfParams{2000000, 64, 1},
          EsfParams{100, 63, 1}, EsfParams{100, 2, 1}, EsfParams{100, 512, 1}}) {
        EXPECT_THROW(bad.Validate(), InvalidArgument);
        EXPECT_THROW(Esf(points, bad), InvalidArgument);
    }
}

TEST(Esf, PinnedOnARealView) {
    const auto path = OE3D_DATA_OR_SKIP("fixtures/objects/good_bottle.pcd");
    const io::PointCloud cloud = io::LoadCloud(path);
    const Vector h = Esf(cloud, EsfParams{});
    ExpectHistogram(h);
    // Pinned values of this implementation (seed 1, 20,000 triplets): a change of definition,
    // of the random draws or of the arithmetic shows here.
    const double masses[kEsfHistograms] = {0.0763357952,  0.00471636606, 0.0887699425, 0.0544676036,
                                           0.00829656422, 0.0851780623,  0.240795255,  0.0202910267,
                                           0.280766249,   0.140383124};
    for (int k = 0; k < kEsfHistograms; ++k) EXPECT_NEAR(Mass(h, k), masses[k], 1e-6) << k;
    EXPECT_FLOAT_EQ(h(0), 3.96720607e-05f);
    EXPECT_FLOAT_EQ(h(200), 0.000595245569f);
    EXPECT_FLOAT_EQ(h(400), 0.00814380217f);
    EXPECT_FLOAT_EQ(h(600), 0.000663725135f);
    EXPECT_FLOAT_EQ(h(620), 0.0046882173f);
}

}  // namespace
}  // namespace oe3d::features
