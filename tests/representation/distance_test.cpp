#include "oe3d/representation/distance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"

namespace oe3d::representation {
namespace {

// A normalised histogram with some empty bins (so chi-squared's skipped bins are exercised).
std::vector<float> RandomHistogram(Rng& rng, int n) {
    std::vector<float> h(n);
    double sum = 0.0;
    for (auto& v : h) {
        v = rng.Uniform() < 0.3 ? 0.0f : static_cast<float>(rng.Uniform());
        sum += v;
    }
    for (auto& v : h) v = static_cast<float>(v / sum);
    return h;
}

// ChiSquared computes a block's float terms vectorised and adds them in double in order: bit
// for bit the one-bin-at-a-time loop it replaced (every stored distance depends on it), for
// every length around the block size and with empty bins; and BinsInUnitRange (checked in
// blocks) finds a bad bin wherever it is.
TEST(DistanceTest, ChiSquaredIsBitForBitTheSequentialLoopAndBinChecksFindEveryBadBin) {
    Rng rng(11);
    for (const int n : {1, 7, 63, 64, 65, 90, 127, 128, 129, 153, 300}) {
        for (int trial = 0; trial < 20; ++trial) {
            // Bins in [0, 1), a third of them empty (not normalised: an all-empty pair is fine).
            auto bins = [&] {
                std::vector<float> h(static_cast<std::size_t>(n));
                for (auto& v : h)
                    v = rng.Uniform() < 0.3 ? 0.0f : static_cast<float>(rng.Uniform());
                return h;
            };
            const auto p = bins();
            const auto q = bins();
            double sum = 0.0;
            for (int i = 0; i < n; ++i) {
                const float s = p[i] + q[i];
                if (s != 0.0f) {
                    const float d = p[i] - q[i];
                    sum += static_cast<double>(d * d / s);
                }
            }
            EXPECT_EQ(ChiSquared(p, q), 0.5 * sum) << n;
            EXPECT_TRUE(BinsInUnitRange(p));
            auto bad = p;
            const auto at = static_cast<std::size_t>(rng.Below(static_cast<std::uint64_t>(n)));
            for (const float value : {-1e-3f, 1.01f, std::nanf(""), INFINITY}) {
                bad[at] = value;
                EXPECT_FALSE(BinsInUnitRange(bad)) << n << " " << at << " " << value;
            }
        }
    }
}

// Many rows at once (four sums interleaved, then one at a time for the rest) give each row's
// ChiSquared bit for bit, for every row count around the group of four and every length around
// the block; HistogramDistances the same for every kind.
TEST(DistanceTest, DistancesToManyRowsAreEachRowsDistanceBitForBit) {
    Rng rng(5);
    // Bins in [0, 1), a third of them empty (an all-empty pair is fine).
    const auto bins = [&](int n) {
        std::vector<float> h(static_cast<std::size_t>(n));
        for (auto& v : h) v = rng.Uniform() < 0.3 ? 0.0f : static_cast<float>(rng.Uniform());
        return h;
    };
    for (const int n : {1, 63, 64, 65, 160, 300}) {
        for (const int count : {0, 1, 3, 4, 5, 8, 11}) {
            const auto p = bins(n);
            std::vector<std::vector<float>> stored;
            std::vector<std::span<const float>> rows;
            for (int r = 0; r < count; ++r) stored.push_back(bins(n));
            if (count > 1) stored[1] = p;  // a distance of exactly 0
            for (const auto& row : stored) rows.emplace_back(row);
            for (const auto kind : {DistanceKind::kChiSquared, DistanceKind::kJensenShannon,
                                    DistanceKind::kEuclidean, DistanceKind::kManhattan}) {
                std::vector<double> out(static_cast<std::size_t>(count), -1.0);
                HistogramDistances(kind, p, rows, out);
                for (int r = 0; r < count; ++r) {
                    EXPECT_EQ(out[r], HistogramDistance(kind, p, stored[r]))
                        << DistanceKindName(kind) << " n=" << n << " row " << r << "/" << count;
                }
            }
            std::vector<double> chi(static_cast<std::size_t>(count), -1.0);
            ChiSquaredToRows(p, rows, chi);
            for (int r = 0; r < count; ++r) EXPECT_EQ(chi[r], ChiSquared(p, stored[r]));
        }
    }
}

TEST(DistanceTest, EachDistanceMatchesADirectLoop) {
    Rng rng(7);
    for (int trial = 0; trial < 50; ++trial) {
        const int n = 1 + static_cast<int>(rng.Below(300));
        const auto p = RandomHistogram(rng, n);
        const auto q = RandomHistogram(rng, n);
        double chi = 0.0, js = 0.0, euclid = 0.0, manhattan = 0.0;
        for (int i = 0; i < n; ++i) {
            const double a = p[i], b = q[i];
            if (a + b > 0.0) chi += (a - b) * (a - b) / (a + b);
            const double m = (a + b) / 2.0;
            if (a > 0.0) js += 0.5 * a * std::log(a / m);
            if (b > 0.0) js += 0.5 * b * std::log(b / m);
            euclid += (a - b) * (a - b);
            manhattan += std::abs(a - b);
        }
        chi *= 0.5;
        EXPECT_NEAR(ChiSquared(p, q), chi, 1e-6);
        EXPECT_NEAR(JensenShannon(p, q), js, 1e-9);
        EXPECT_NEAR(SquaredEuclidean(p, q), euclid, 1e-6);
        EXPECT_NEAR(Euclidean(p, q), std::sqrt(euclid), 1e-6);
        EXPECT_NEAR(Manhattan(p, q), manhattan, 1e-6);
        EXPECT_EQ(HistogramDistance(DistanceKind::kChiSquared, p, q), ChiSquared(p, q));
        EXPECT_EQ(HistogramDistance(DistanceKind::kJensenShannon, p, q), JensenShannon(p, q));
        EXPECT_EQ(HistogramDistance(DistanceKind::kEuclidean, p, q), Euclidean(p, q));
        EXPECT_EQ(HistogramDistance(DistanceKind::kManhattan, p, q), Manhattan(p, q));
    }
}

TEST(DistanceTest, KnownValues) {
    const std::vector<float> p = {1.0f, 0.0f, 0.0f};
    const std::vector<float> q = {0.0f, 1.0f, 0.0f};
    // Disjoint histograms: chi-squared 1, Jensen-Shannon ln 2.
    EXPECT_DOUBLE_EQ(ChiSquared(p, q), 1.0);
    EXPECT_NEAR(JensenShannon(p, q), std::log(2.0), 1e-12);
    EXPECT_DOUBLE_EQ(Manhattan(p, q), 2.0);
    EXPECT_NEAR(Euclidean(p, q), std::sqrt(2.0), 1e-7);
    // Identical histograms: zero, and the all-zero bin is skipped rather than 0/0.
    EXPECT_EQ(ChiSquared(p, p), 0.0);
    EXPECT_EQ(JensenShannon(p, p), 0.0);
    const std::vector<float> empty;
    EXPECT_EQ(ChiSquared(empty, empty), 0.0);
}

TEST(DistanceTest, ChiSquaredIsHomogeneousOfDegreeOne) {
    Rng rng(3);
    const auto p = RandomHistogram(rng, 70);
    const auto q = RandomHistogram(rng, 70);
    std::vector<float> p2(p), q2(q);
    for (auto& v : p2) v *= 0.25f;
    for (auto& v : q2) v *= 0.25f;
    EXPECT_NEAR(ChiSquared(p2, q2), 0.25 * ChiSquared(p, q), 1e-7);
}

TEST(DistanceTest, NamesRoundTripAndUnknownNamesAreRejected) {
    for (auto kind : {DistanceKind::kChiSquared, DistanceKind::kJensenShannon,
                      DistanceKind::kEuclidean, DistanceKind::kManhattan}) {
        EXPECT_EQ(ParseDistanceKind(DistanceKindName(kind)), kind);
    }
    EXPECT_THROW(ParseDistanceKind("cosine"), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::representation
