#include "oe3d/dictionary/kmeans.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"

namespace oe3d::dictionary {
namespace {

FeatureMatrix RandomMatrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
    Rng rng(seed);
    FeatureMatrix m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
        for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = static_cast<float>(rng.Uniform());
    }
    return m;
}

// Rows like spin images: non-negative, sparse-ish, each summing to 1.
FeatureMatrix SpinLike(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
    Rng rng(seed);
    FeatureMatrix m = FeatureMatrix::Zero(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
        for (int p = 0; p < 40; ++p) {
            m(i, static_cast<Eigen::Index>(rng.Below(static_cast<std::uint64_t>(cols)))) += 1.0f;
        }
        m.row(i) /= m.row(i).sum();
    }
    return m;
}

double ExactDistance(const FeatureMatrix& a, Eigen::Index i, const FeatureMatrix& b,
                     Eigen::Index j) {
    double sum = 0.0;
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
        const double d = static_cast<double>(a(i, c)) - static_cast<double>(b(j, c));
        sum += d * d;
    }
    return sum;
}

std::vector<int> BruteNearest(const FeatureMatrix& words, const FeatureMatrix& features) {
    std::vector<int> nearest(static_cast<std::size_t>(features.rows()));
    for (Eigen::Index i = 0; i < features.rows(); ++i) {
        double best = std::numeric_limits<double>::infinity();
        for (Eigen::Index j = 0; j < words.rows(); ++j) {
            const double d = ExactDistance(features, i, words, j);
            if (d < best) {
                best = d;
                nearest[static_cast<std::size_t>(i)] = static_cast<int>(j);
            }
        }
    }
    return nearest;
}

// The optimal k-means objective by enumerating every labelling of the rows (k^n of them).
double BruteForceOptimum(const FeatureMatrix& data, int k) {
    const auto n = static_cast<int>(data.rows());
    std::vector<int> label(static_cast<std::size_t>(n), 0);
    double best = std::numeric_limits<double>::infinity();
    while (true) {
        Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k, data.cols());
        std::vector<int> sizes(static_cast<std::size_t>(k), 0);
        for (int i = 0; i < n; ++i) {
            sums.row(label[i]) += data.row(i).cast<double>();
            ++sizes[label[i]];
        }
        bool all_used = true;
        for (int j = 0; j < k; ++j) all_used = all_used && sizes[j] > 0;
        if (all_used) {
            double objective = 0.0;
            for (int i = 0; i < n; ++i) {
                const Eigen::RowVectorXd mean = sums.row(label[i]) / sizes[label[i]];
                objective += (data.row(i).cast<double>() - mean).squaredNorm();
            }
            best = std::min(best, objective);
        }
        int pos = 0;
        while (pos < n && ++label[pos] == k) label[pos++] = 0;
        if (pos == n) break;
    }
    return best;
}

TEST(KMeans, BestOfSeveralSeedsReachesTheBruteForceOptimum) {
    for (int k = 2; k <= 3; ++k) {
        for (std::uint64_t data_seed = 1; data_seed <= 3; ++data_seed) {
            const FeatureMatrix data = RandomMatrix(10, 2, 100 + data_seed);
            const double optimum = BruteForceOptimum(data, k);
            double best = std::numeric_limits<double>::infinity();
            for (std::uint64_t seed = 1; seed <= 10; ++seed) {
                KMeansParams params;
                params.clusters = k;
                params.seed = seed;
                params.tolerance = 0.0;
                const KMeansResult result = KMeans(data, params);
                // The reported objective is the objective of the reported centres.
                EXPECT_NEAR(result.objective, KMeansObjective(result.centres, data), 1e-12);
                EXPECT_GE(result.objective, optimum * (1 - 1e-6));
                best = std::min(best, result.objective);
            }
            EXPECT_NEAR(best, optimum, 1e-6 * optimum) << "k " << k << " data " << data_seed;
        }
    }
}

TEST(KMeans, ConvergedResultIsAFixedPointOfLloyd) {
    const FeatureMatrix data = SpinLike(600, 45, 7);
    KMeansParams params;
    params.clusters = 12;
    params.tolerance = 0.0;
    params.max_iterations = 500;
    const KMeansResult result = KMeans(data, params);
    ASSERT_LT(result.iterations, 500);
    // Assignment = brute-force nearest centre; centres = means of their rows.
    EXPECT_EQ(result.assignment, BruteNearest(result.centres, data));
    std::vector<int> sizes(12, 0);
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(12, 45);
    for (Eigen::Index i = 0; i < data.rows(); ++i) {
        sums.row(result.assignment[i]) += data.row(i).cast<double>();
        ++sizes[result.assignment[i]];
    }
    for (int j = 0; j < 12; ++j) {
        ASSERT_GT(sizes[j], 0);
        const Eigen::RowVectorXd mean = sums.row(j) / sizes[j];
        EXPECT_LT((mean - result.centres.row(j).cast<double>()).cwiseAbs().maxCoeff(), 1e-6);
    }
}

TEST(KMeans, SameSeedSameResultOnAnyNumberOfThreads) {
    const FeatureMatrix data = SpinLike(3000, 153, 11);
    KMeansParams params;
    params.clusters = 20;
    params.seed = 5;
    const KMeansResult one = KMeans(data, params);
    for (int threads : {2, 3}) {
        params.threads = threads;
        const KMeansResult many = KMeans(data, params);
        EXPECT_TRUE(one.centres == many.centres) << threads << " threads";
        EXPECT_EQ(one.assignment, many.assignment);
        EXPECT_EQ(one.objective, many.objective);
        EXPECT_EQ(one.iterations, many.iterations);
    }
    params.seed = 6;
    EXPECT_FALSE(KMeans(data, params).centres == one.centres);
}

TEST(KMeans, IterationsLowerTheObjectiveMonotonically) {
    const FeatureMatrix data = SpinLike(1500, 45, 3);
    double previous = std::numeric_limits<double>::infinity();
    for (int iterations = 0; iterations <= 8; ++iterations) {
        KMeansParams params;
        params.clusters = 15;
        params.max_iterations = iterations;
        params.tolerance = 0.0;
        const double objective = KMeans(data, params).objective;
        EXPECT_LE(objective, previous * (1 + 1e-12)) << iterations;
        previous = objective;
    }
}

TEST(KMeans, EmptyClusterIsReseededFromTheFarthestPoint) {
    // Two tight groups; the third initial centre is far from everything and gets no rows.
    FeatureMatrix data(6, 1);
    data << 0.0f, 0.1f, 0.2f, 10.0f, 10.1f, 13.0f;
    FeatureMatrix initial(3, 1);
    initial << 0.1f, 10.0f, 1000.0f;
    KMeansParams params;
    params.tolerance = 0.0;
    const KMeansResult result = Lloyd(data, initial, params);
    // The farthest row (13.0, from centre 10.0) takes the empty cluster.
    std::vector<int> sizes(3, 0);
    for (int a : result.assignment) ++sizes[a];
    EXPECT_EQ(sizes, (std::vector<int>{3, 2, 1}));
    EXPECT_FLOAT_EQ(result.centres(2, 0), 13.0f);
    EXPECT_NEAR(result.objective, 0.02 + 0.005, 1e-6);
}

// The fast search must equal a direct loop; where they differ, the two words must be at the
// same distance up to double rounding (an exact tie summed in another order: these discrete
// test rows tie often, e.g. a row sharing no bin with two words of equal norm).
void ExpectBruteForce(const FeatureMatrix& words, const FeatureMatrix& features, int threads) {
    const auto fast = NearestCentres(words, features, threads);
    const auto brute = BruteNearest(words, features);
    ASSERT_EQ(fast.size(), brute.size());
    for (std::size_t i = 0; i < fast.size(); ++i) {
        if (fast[i] == brute[i]) continue;
        const auto row = static_cast<Eigen::Index>(i);
        const double a = ExactDistance(features, row, words, fast[i]);
        const double b = ExactDistance(features, row, words, brute[i]);
        EXPECT_NEAR(a, b, 1e-12 * b) << "row " << i;
    }
}

TEST(KMeans, EveryIterationsAssignmentIsTheBruteForceNearest) {
    // Lloyd skips the search for rows that Hamerly's bounds prove unchanged: after any number
    // of iterations the assignment must still be the brute-force nearest centre.
    const FeatureMatrix data = SpinLike(2000, 45, 13);
    for (int iterations = 1; iterations <= 12; ++iterations) {
        KMeansParams params;
        params.clusters = 25;
        params.max_iterations = iterations;
        params.tolerance = 0.0;
        const KMeansResult result = KMeans(data, params);
        const auto brute = BruteNearest(result.centres, data);
        for (std::size_t i = 0; i < brute.size(); ++i) {
            if (result.assignment[i] == brute[i]) continue;
            const auto row = static_cast<Eigen::Index>(i);
            EXPECT_NEAR(ExactDistance(data, row, result.centres, result.assignment[i]),
                        ExactDistance(data, row, result.centres, brute[i]), 1e-12)
                << "iteration " << iterations << " row " << i;
        }
        EXPECT_NEAR(result.objective, KMeansObjective(result.centres, data), 1e-9);
    }
}

// Plain Lloyd's from the same k-means++ start: a full nearest search of every row per
// iteration (NearestCentres), each centre the mean of its rows (double sums in row order), an
// empty cluster reseeded from the row farthest from its centre, the same stopping rules.
KMeansResult PlainKMeans(const FeatureMatrix& data, const KMeansParams& params) {
    Rng rng(params.seed);
    KMeansResult result;
    result.centres = KMeansPlusPlus(data, FeatureMatrix(0, data.cols()), params.clusters, rng);
    const Eigen::Index n = data.rows(), k = params.clusters;
    auto distances = [&] {
        std::vector<double> distance(static_cast<std::size_t>(n));
        for (Eigen::Index i = 0; i < n; ++i) {
            distance[i] = KMeansObjective(result.centres.row(result.assignment[i]), data.row(i));
        }
        return distance;
    };
    result.assignment = NearestCentres(result.centres, data);
    result.objective = KMeansObjective(result.centres, data);
    for (int iteration = 0; iteration < params.max_iterations; ++iteration) {
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> sums =
            Eigen::MatrixXd::Zero(k, data.cols());
        std::vector<std::int64_t> sizes(static_cast<std::size_t>(k), 0);
        for (Eigen::Index i = 0; i < n; ++i) {
            sums.row(result.assignment[i]) += data.row(i).cast<double>();
            ++sizes[result.assignment[i]];
        }
        const std::vector<double> distance = distances();
        std::vector<char> taken(static_cast<std::size_t>(n), 0);
        for (Eigen::Index j = 0; j < k; ++j) {
            if (sizes[j] > 0) {
                result.centres.row(j) = (sums.row(j) / static_cast<double>(sizes[j])).cast<float>();
                continue;
            }
            Eigen::Index far = -1;
            for (Eigen::Index i = 0; i < n; ++i) {
                if (!taken[i] && (far < 0 || distance[i] > distance[far])) far = i;
            }
            taken[far] = 1;
            result.centres.row(j) = data.row(far);
        }
        const std::vector<int> previous = result.assignment;
        result.assignment = NearestCentres(result.centres, data);
        const double objective = KMeansObjective(result.centres, data);
        const double improvement = result.objective - objective;
        result.objective = objective;
        result.iterations = iteration + 1;
        if (previous == result.assignment) break;
        if (improvement <= params.tolerance * std::max(objective, 0.0) && improvement >= 0.0) {
            break;
        }
    }
    return result;
}

TEST(KMeans, EqualsPlainLloydBitForBit) {
    // KMeans skips searches by bounds, measures distances four rows at a time and sums the
    // rows during its pass: none of it may change a bit of the result. Spin-image-like rows
    // (in the second set three quarters are copies of three rows: exact ties), several seeds.
    FeatureMatrix duplicated = SpinLike(400, 45, 31);
    for (Eigen::Index i = 0; i < 300; ++i) duplicated.row(i) = duplicated.row(i % 3);
    const FeatureMatrix sets[] = {SpinLike(3000, 153, 29), duplicated};
    for (const FeatureMatrix& data : sets) {
        for (std::uint64_t seed : {1, 2, 3}) {
            KMeansParams params;
            params.clusters = 40;
            params.seed = seed;
            const KMeansResult fast = KMeans(data, params);
            const KMeansResult plain = PlainKMeans(data, params);
            EXPECT_TRUE(fast.centres == plain.centres) << "seed " << seed;
            EXPECT_EQ(fast.assignment, plain.assignment) << "seed " << seed;
            EXPECT_EQ(fast.objective, plain.objective) << "seed " << seed;
            EXPECT_EQ(fast.iterations, plain.iterations) << "seed " << seed;
        }
    }
}

TEST(NearestCentres, EqualsABruteForceLoop) {
    const FeatureMatrix words = SpinLike(90, 153, 21);
    const FeatureMatrix features = SpinLike(5000, 153, 22);
    ExpectBruteForce(words, features, 1);
    ExpectBruteForce(words, features, 2);
    const FeatureMatrix dense_words = RandomMatrix(33, 7, 23);
    const FeatureMatrix dense = RandomMatrix(2000, 7, 24);
    EXPECT_EQ(NearestCentres(dense_words, dense), BruteNearest(dense_words, dense));
}

TEST(NearestCentres, TiesGoToTheLowestIndexAndNearTiesAreExact) {
    FeatureMatrix words(4, 2);
    words << 1.0f, 0.0f, 0.0f, 1.0f, 1.0f, 0.0f, -1.0f, 0.0f;
    FeatureMatrix features(3, 2);
    // Equidistant from words 0, 1 (and 2, a duplicate of 0); nearer to 1 by one float ulp.
    features << 0.5f, 0.5f, 0.5f, std::nextafter(0.5f, 1.0f), 1.0f, 0.0f;
    EXPECT_EQ(NearestCentres(words, features), (std::vector<int>{0, 1, 0}));
    EXPECT_EQ(NearestCentres(words, features), BruteNearest(words, features));
}

TEST(WordHistogram, CountsNearestWordsAndSumsToOne) {
    FeatureMatrix words(3, 1);
    words << 0.0f, 1.0f, 2.0f;
    FeatureMatrix features(4, 1);
    features << 0.1f, 0.9f, 1.1f, 5.0f;
    const Vector h = WordHistogram(words, features);
    ASSERT_EQ(h.size(), 3);
    EXPECT_FLOAT_EQ(h[0], 0.25f);
    EXPECT_FLOAT_EQ(h[1], 0.5f);
    EXPECT_FLOAT_EQ(h[2], 0.25f);
    const Vector none = WordHistogram(words, FeatureMatrix(0, 1));
    EXPECT_EQ(none.size(), 3);
    EXPECT_EQ(none.sum(), 0.0f);
}

TEST(KMeans, BadInputsThrowTheRightErrors) {
    const FeatureMatrix data = RandomMatrix(5, 3, 1);
    KMeansParams params;
    params.clusters = 6;
    EXPECT_THROW(KMeans(data, params), InvalidInput);
    params.clusters = 0;
    EXPECT_THROW(KMeans(data, params), InvalidArgument);
    params.clusters = 2;
    params.max_iterations = -1;
    EXPECT_THROW(KMeans(data, params), InvalidArgument);
    params.max_iterations = 10;
    params.tolerance = std::nan("");
    EXPECT_THROW(KMeans(data, params), InvalidArgument);
    params.tolerance = 0.0;
    params.threads = -1;
    EXPECT_THROW(KMeans(data, params), InvalidArgument);
    params.threads = 1;
    FeatureMatrix bad = data;
    bad(2, 1) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(KMeans(bad, params), InvalidInput);
    EXPECT_THROW(NearestCentres(RandomMatrix(3, 4, 2), data), InvalidArgument);
    EXPECT_THROW(NearestCentres(FeatureMatrix(0, 3), data), InvalidInput);
    EXPECT_TRUE(NearestCentres(FeatureMatrix(0, 3), FeatureMatrix(0, 3)).empty());
    Rng rng(1);
    EXPECT_THROW(KMeansPlusPlus(data, FeatureMatrix(0, 3), 6, rng), InvalidInput);
}

TEST(KMeansPlusPlus, NeverPicksARowThatCoincidesWithACentre) {
    // Four distinct rows, each repeated many times: four centres must be the four values.
    FeatureMatrix data(400, 1);
    for (int i = 0; i < 400; ++i) data(i, 0) = static_cast<float>(i % 4);
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        Rng rng(seed);
        const FeatureMatrix centres = KMeansPlusPlus(data, FeatureMatrix(0, 1), 4, rng);
        std::vector<float> values(centres.data(), centres.data() + 4);
        std::sort(values.begin(), values.end());
        EXPECT_EQ(values, (std::vector<float>{0.0f, 1.0f, 2.0f, 3.0f})) << seed;
    }
}

}  // namespace
}  // namespace oe3d::dictionary
