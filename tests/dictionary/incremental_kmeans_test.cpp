#include "oe3d/dictionary/incremental_kmeans.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"
#include "oe3d/dictionary/kmeans.h"

namespace oe3d::dictionary {
namespace {

// Approximately normal from the sum of uniforms (Irwin-Hall), enough for synthetic blobs.
float Noise(Rng& rng) {
    double sum = 0.0;
    for (int i = 0; i < 12; ++i) sum += rng.Uniform();
    return static_cast<float>(sum - 6.0);
}

// A stream of views drawn from a mixture of `blobs` Gaussian blobs in `dims` dimensions. Each
// view draws from `spread` consecutive blobs from a random first one, so with spread < blobs
// early views do not show every blob (a drifting stream).
std::vector<FeatureMatrix> Stream(int views, int rows, int blobs, int dims, std::uint64_t seed,
                                  int spread, float noise = 0.3f) {
    Rng rng(seed);
    FeatureMatrix centres(blobs, dims);
    for (int b = 0; b < blobs; ++b) {
        for (int d = 0; d < dims; ++d) centres(b, d) = static_cast<float>(rng.Uniform() * 10.0);
    }
    std::vector<FeatureMatrix> stream;
    for (int v = 0; v < views; ++v) {
        FeatureMatrix view(rows, dims);
        const int first = static_cast<int>(rng.Below(static_cast<std::uint64_t>(blobs)));
        for (int r = 0; r < rows; ++r) {
            const int b =
                (first + static_cast<int>(rng.Below(static_cast<std::uint64_t>(spread)))) % blobs;
            for (int d = 0; d < dims; ++d) view(r, d) = centres(b, d) + noise * Noise(rng);
        }
        stream.push_back(view);
    }
    return stream;
}

FeatureMatrix StackAll(const std::vector<FeatureMatrix>& views) {
    Eigen::Index rows = 0;
    for (const auto& v : views) rows += v.rows();
    FeatureMatrix all(rows, views.front().cols());
    Eigen::Index at = 0;
    for (const auto& v : views) {
        all.middleRows(at, v.rows()) = v;
        at += v.rows();
    }
    return all;
}

// Teaches the stream view by view and returns the dictionary.
IncrementalKMeans Teach(const std::vector<FeatureMatrix>& stream,
                        const IncrementalKMeansParams& params) {
    IncrementalKMeans dictionary(params);
    const std::span<const FeatureMatrix> all(stream);
    dictionary.Create(all.subspan(0, 1));
    for (std::size_t v = 1; v < stream.size(); ++v) {
        dictionary.Update(all.subspan(0, v), all.subspan(v, 1));
    }
    return dictionary;
}

double BestBatchObjective(const FeatureMatrix& all, int clusters) {
    KMeansParams params;
    params.clusters = clusters;
    double best = std::numeric_limits<double>::infinity();
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        params.seed = seed;
        best = std::min(best, KMeans(all, params).objective);
    }
    return best;
}

double StreamObjective(const std::vector<FeatureMatrix>& stream, UpdateRule rule, int restarts) {
    IncrementalKMeansParams params;
    params.max_words = 25;
    params.rule = rule;
    params.restarts = restarts;
    const IncrementalKMeans dictionary = Teach(stream, params);
    EXPECT_EQ(dictionary.NumWords(), 25);
    std::int64_t total = 0;
    for (auto c : dictionary.counts()) total += c;
    const FeatureMatrix all = StackAll(stream);
    EXPECT_EQ(total, all.rows());  // every feature is counted exactly once
    return KMeansObjective(dictionary.words(), all);
}

TEST(IncrementalKMeans, StreamApproachesBatchKMeans) {
    // Five overlapping blobs clustered into 25 words (a continuum, like spin images).
    // Stationary: every view samples every blob; drifting: each view shows one blob.
    for (const int spread : {5, 1}) {
        const auto stream = Stream(30, 40, 5, 8, 3, spread, 1.5f);
        const double batch = BestBatchObjective(StackAll(stream), 25);
        const double warm = StreamObjective(stream, UpdateRule::kRecluster, 0);
        const double restarted = StreamObjective(stream, UpdateRule::kRecluster, 1);
        const double sequential = StreamObjective(stream, UpdateRule::kSequential, 0);
        // Measured (seed 3): stationary 0.994 / 1.002 / 1.048, drifting 1.080 / 0.990 / -.
        EXPECT_LT(warm, 1.15 * batch) << spread << ": " << warm << " vs " << batch;
        EXPECT_LT(restarted, 1.05 * batch) << spread << ": " << restarted << " vs " << batch;
        if (spread == 5) {
            // MacQueen's single pass is rougher.
            EXPECT_LT(sequential, 1.15 * batch) << sequential << " vs " << batch;
        }
    }
}

TEST(IncrementalKMeans, FreshRestartEscapesTheFirstViewsLocalOptimum) {
    // 25 well separated blobs, each view shows 6 of them: the first view's words sit in a bad
    // local optimum that warm-started Lloyd cannot leave (measured 17x the batch objective).
    const auto stream = Stream(30, 40, 25, 8, 3, 6, 0.3f);
    const double batch = BestBatchObjective(StackAll(stream), 25);
    const double warm = StreamObjective(stream, UpdateRule::kRecluster, 0);
    const double restarted = StreamObjective(stream, UpdateRule::kRecluster, 1);
    EXPECT_GT(warm, 5.0 * batch);
    EXPECT_LT(restarted, 2.0 * batch) << restarted << " vs " << batch;
}

TEST(IncrementalKMeans, SmallFirstViewGrowsTheDictionaryToMaxWords) {
    const auto stream = Stream(4, 30, 10, 5, 8, 10);
    for (auto rule : {UpdateRule::kRecluster, UpdateRule::kSequential}) {
        IncrementalKMeansParams params;
        params.max_words = 70;
        params.rule = rule;
        IncrementalKMeans dictionary(params);
        const std::span<const FeatureMatrix> all(stream);
        dictionary.Create(all.subspan(0, 1));
        EXPECT_EQ(dictionary.NumWords(), 30);  // min(V^c, features)
        dictionary.Update(all.subspan(0, 1), all.subspan(1, 1));
        EXPECT_EQ(dictionary.NumWords(), 60);
        dictionary.Update(all.subspan(0, 2), all.subspan(2, 2));
        EXPECT_EQ(dictionary.NumWords(), 70);
        std::int64_t total = 0;
        for (auto c : dictionary.counts()) total += c;
        EXPECT_EQ(total, 120);
    }
}

TEST(IncrementalKMeans, SameSeedSameWordsAndSaveLoadContinuesIdentically) {
    const auto stream = Stream(12, 30, 15, 6, 4, 15);
    const std::span<const FeatureMatrix> all(stream);
    for (auto rule : {UpdateRule::kRecluster, UpdateRule::kSequential}) {
        IncrementalKMeansParams params;
        params.max_words = 40;  // grows after the first view: uses the generator
        params.rule = rule;
        IncrementalKMeans a(params), b(params);
        a.Create(all.subspan(0, 1));
        b.Create(all.subspan(0, 1));
        for (std::size_t v = 1; v < 6; ++v) {
            a.Update(all.subspan(0, v), all.subspan(v, 1));
            b.Update(all.subspan(0, v), all.subspan(v, 1));
        }
        EXPECT_TRUE(a.words() == b.words());
        ByteWriter out;
        a.Save(out);
        ByteReader in(out.bytes(), "test");
        IncrementalKMeans loaded = IncrementalKMeans::Load(in);
        in.ExpectEnd();
        EXPECT_TRUE(loaded.words() == a.words());
        EXPECT_EQ(loaded.counts(), a.counts());
        for (std::size_t v = 6; v < stream.size(); ++v) {
            a.Update(all.subspan(0, v), all.subspan(v, 1));
            loaded.Update(all.subspan(0, v), all.subspan(v, 1));
        }
        EXPECT_TRUE(loaded.words() == a.words());
        EXPECT_EQ(loaded.counts(), a.counts());
    }
}

TEST(IncrementalKMeans, BadInputsThrowTheRightErrors) {
    IncrementalKMeansParams params;
    params.max_words = 0;
    EXPECT_THROW(IncrementalKMeans{params}, InvalidArgument);
    params.max_words = 5;
    IncrementalKMeans dictionary(params);
    std::vector<FeatureMatrix> none{FeatureMatrix(0, 4)};
    EXPECT_THROW(dictionary.Create(none), InvalidInput);
    std::vector<FeatureMatrix> mixed{FeatureMatrix::Ones(3, 4), FeatureMatrix::Ones(3, 5)};
    EXPECT_THROW(dictionary.Create(mixed), InvalidInput);
    std::vector<FeatureMatrix> good{FeatureMatrix::Random(10, 4)};
    dictionary.Create(good);
    EXPECT_THROW(dictionary.Create(good), InvalidArgument);
    std::vector<FeatureMatrix> wide{FeatureMatrix::Random(3, 5)};
    EXPECT_THROW(dictionary.Update(good, wide), InvalidInput);
    // A view without features changes nothing.
    const FeatureMatrix before = dictionary.words();
    dictionary.Update(good, none);
    EXPECT_TRUE(dictionary.words() == before);

    ByteWriter out;
    dictionary.Save(out);
    auto bytes = out.bytes();
    bytes.resize(bytes.size() - 3);
    ByteReader truncated(bytes, "test");
    EXPECT_THROW(IncrementalKMeans::Load(truncated), FormatError);
    ByteWriter other;
    other.Header("XXXX", 1);
    ByteReader wrong(other.bytes(), "test");
    EXPECT_THROW(IncrementalKMeans::Load(wrong), FormatError);
}

}  // namespace
}  // namespace oe3d::dictionary
