// PCL 1.13's pcl::ESFEstimation as the oracle of Esf (esf.h). PCL seeds rand() from the clock,
// so the check is statistical: over the 28 views of the features oracle test (pcl_oracle_test),
// the distance between our histogram and PCL's is no larger than between two PCL runs of the
// same view.
//
// Measure: L1 = sum_i |a_i - b_i| between two 640-bin histograms (each sums to 1, so L1 is in
// [0, 2]). Per view: three PCL runs, each on its own seeded shuffle of the points (PCL reseeds
// from time(nullptr) on every call, so two calls within one second on one point order would
// draw the same triplets; the shuffle makes the draws independent), and ours with seeds 1, 2, 3.
//   pcl_pcl  = mean L1 over the 3 pairs of PCL runs,
//   ours_pcl = mean L1 over the 9 (our seed, PCL run) pairs.
// Pass: summed over the 28 views, ours_pcl <= 1.05 x pcl_pcl (the precise check: an
// off-by-one line walk gives 2.76), and on every view ours_pcl <= 2 x pcl_pcl, a bound for
// gross errors only: one view's three PCL pairs are a noisy estimate, and a per-view bound of
// 1.35 failed 4 of 12 repeated runs (per-view ratios up to 1.59) while the total never
// exceeded 1.05. docs/features.md ("ESF") records the measured figures.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "oe3d/core/random.h"
#include "oe3d/features/esf.h"
#include "oe3d/io/cloud_file.h"
#include "oracle_views.h"
#include "pcl_esf_reference.h"
#include "test_data.h"

namespace oe3d::features {
namespace {

constexpr double kTotalMargin = 1.05;
constexpr double kViewMargin = 2.0;
// PCL's ESF draws its triplets from an unseeded generator, so its run-to-run spread is itself a
// sample: on a sparse view (wrgbd_apple) three runs' mean pairwise distance ranged 0.07-0.16, and
// the per-view bound failed about one full run in ten on PCL's noise alone. Six runs per side
// average 15 pairs instead of 3.
constexpr int kRuns = 6;
constexpr double kPairs = kRuns * (kRuns - 1) / 2.0;

double L1(const std::vector<float>& a, const std::vector<float>& b) {
    double sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) sum += std::abs(double(a[i]) - double(b[i]));
    return sum;
}

double ChiSquared(const std::vector<float>& a, const std::vector<float>& b) {
    double sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double s = double(a[i]) + double(b[i]);
        if (s > 0) sum += (double(a[i]) - double(b[i])) * (double(a[i]) - double(b[i])) / s;
    }
    return 0.5 * sum;
}

std::vector<float> Bins(const Vector& v) { return {v.data(), v.data() + v.size()}; }

TEST(PclEsfOracle, OursIsAsCloseToPclAsPclIsToItself) {
    double total_pcl_pcl = 0.0, total_ours_pcl = 0.0, total_ours_ours = 0.0;
    double chi_pcl_pcl = 0.0, chi_ours_pcl = 0.0;
    int views = 0;
    for (const std::string& view : OracleViews()) {
        const auto path = OE3D_DATA_OR_SKIP(view);
        const io::PointCloud cloud = io::LoadCloud(path);
        std::vector<std::vector<float>> pcl, ours;
        for (int run = 0; run < kRuns; ++run) {
            std::vector<Eigen::Vector3f> points = cloud.points;
            Rng(100 + run).Shuffle(std::span<Eigen::Vector3f>(points));
            std::vector<float> xyz;
            for (const auto& p : points) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
            pcl.push_back(pcl_reference::PclEsf(xyz).Compute());
            ASSERT_EQ(pcl.back().size(), std::size_t(kEsfBins));
            ours.push_back(Bins(Esf(cloud, EsfParams{20000, 64, std::uint64_t(run + 1)})));
        }
        double pcl_pcl = 0.0, ours_pcl = 0.0, ours_ours = 0.0, chi_pp = 0.0, chi_op = 0.0;
        for (int a = 0; a < kRuns; ++a) {
            for (int b = 0; b < kRuns; ++b) {
                ours_pcl += L1(ours[a], pcl[b]) / (kRuns * kRuns);
                chi_op += ChiSquared(ours[a], pcl[b]) / (kRuns * kRuns);
                if (b > a) {
                    pcl_pcl += L1(pcl[a], pcl[b]) / kPairs;
                    ours_ours += L1(ours[a], ours[b]) / kPairs;
                    chi_pp += ChiSquared(pcl[a], pcl[b]) / kPairs;
                }
            }
        }
        std::printf(
            "%-45s L1 pcl-pcl %.4f ours-pcl %.4f (ratio %.3f) ours-ours %.4f; "
            "chi2 pcl-pcl %.5f ours-pcl %.5f\n",
            view.c_str(), pcl_pcl, ours_pcl, ours_pcl / pcl_pcl, ours_ours, chi_pp, chi_op);
        EXPECT_LE(ours_pcl, kViewMargin * pcl_pcl) << view;
        total_pcl_pcl += pcl_pcl;
        total_ours_pcl += ours_pcl;
        total_ours_ours += ours_ours;
        chi_pcl_pcl += chi_pp;
        chi_ours_pcl += chi_op;
        ++views;
    }
    std::printf(
        "%d views: mean L1 pcl-pcl %.4f, ours-pcl %.4f (ratio %.3f), ours-ours %.4f; "
        "mean chi2 pcl-pcl %.5f, ours-pcl %.5f (ratio %.3f)\n",
        views, total_pcl_pcl / views, total_ours_pcl / views, total_ours_pcl / total_pcl_pcl,
        total_ours_ours / views, chi_pcl_pcl / views, chi_ours_pcl / views,
        chi_ours_pcl / chi_pcl_pcl);
    EXPECT_LE(total_ours_pcl, kTotalMargin * total_pcl_pcl);
}

}  // namespace
}  // namespace oe3d::features
