#include "oe3d/dictionary/incremental_kmeans.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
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

// Views [from, to) of `all` taught to both dictionaries, each after the views before it.
void UpdateBoth(IncrementalKMeans& a, IncrementalKMeans& b, std::span<const FeatureMatrix> all,
                std::size_t from, std::size_t to) {
    for (std::size_t v = from; v < to; ++v) {
        a.Update(all.subspan(0, v), all.subspan(v, 1));
        b.Update(all.subspan(0, v), all.subspan(v, 1));
    }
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
        const double summary = StreamObjective(stream, UpdateRule::kSummary, 0);
        std::printf("spread %d: warm %.3f, restarted %.3f, sequential %.3f, summary %.3f x batch\n",
                    spread, warm / batch, restarted / batch, sequential / batch, summary / batch);
        // Measured (seed 3): stationary 0.994 / 1.002 / 1.048, drifting 1.080 / 0.990 / -.
        EXPECT_LT(warm, 1.15 * batch) << spread << ": " << warm << " vs " << batch;
        EXPECT_LT(restarted, 1.05 * batch) << spread << ": " << restarted << " vs " << batch;
        EXPECT_LT(summary, 1.15 * batch) << spread << ": " << summary << " vs " << batch;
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
    for (auto rule : {UpdateRule::kRecluster, UpdateRule::kSequential, UpdateRule::kSummary}) {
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

// Loaded from bytes that an owner keeps alive, the words are viewed where they lie (aligned) and
// copied otherwise; a viewed dictionary is saved and learns exactly as the original, and its
// first Update copies the words instead of changing the bytes it views.
TEST(IncrementalKMeans, LoadedWordsAreViewedWhereTheyLieUntilAnUpdate) {
    const auto stream = Stream(12, 30, 15, 6, 4, 15);
    const std::span<const FeatureMatrix> all(stream);
    IncrementalKMeansParams params;
    params.max_words = 40;
    params.rule = UpdateRule::kBounded;
    IncrementalKMeans original(params);
    original.Create(all.subspan(0, 2));
    ByteWriter out;
    original.Save(out);
    for (const std::size_t shift : {0, 1, 4}) {
        SCOPED_TRACE(shift);
        auto buffer = std::make_shared<std::vector<std::uint8_t>>(shift);
        buffer->insert(buffer->end(), out.bytes().begin(), out.bytes().end());
        const std::span<const std::uint8_t> bytes(buffer->data() + shift, out.size());
        ByteReader in(bytes, "test", buffer);
        IncrementalKMeans loaded = IncrementalKMeans::Load(in);
        in.ExpectEnd();
        const auto* first = reinterpret_cast<const std::uint8_t*>(loaded.words().data());
        const bool viewed = first >= bytes.data() && first < bytes.data() + bytes.size();
        EXPECT_EQ(viewed, shift % alignof(float) == 0);
        EXPECT_TRUE(loaded.words() == original.words());
        const std::vector<std::uint8_t> before(bytes.begin(), bytes.end());
        buffer.reset();  // the dictionary keeps what it views alive
        IncrementalKMeans copy = loaded;
        ByteWriter again;
        copy.Save(again);
        EXPECT_EQ(again.bytes(), out.bytes());
        IncrementalKMeans learned = original;
        learned.Update(all.subspan(0, 2), all.subspan(2, 3));
        loaded.Update(all.subspan(0, 2), all.subspan(2, 3));
        EXPECT_TRUE(loaded.words() == learned.words());
        EXPECT_EQ(loaded.counts(), learned.counts());
        EXPECT_TRUE(std::equal(before.begin(), before.end(), bytes.begin()));
        EXPECT_TRUE(copy.words() == original.words());  // the copy still views the old words
    }
    // Without an owner the words are copied; an empty dictionary is created as a new one.
    ByteReader in(out.bytes(), "test");
    EXPECT_TRUE(IncrementalKMeans::Load(in).words() == original.words());
    IncrementalKMeans empty(params);
    ByteWriter empty_out;
    empty.Save(empty_out);
    auto empty_buffer = std::make_shared<std::vector<std::uint8_t>>(empty_out.bytes());
    ByteReader empty_in(*empty_buffer, "test", empty_buffer);
    IncrementalKMeans created = IncrementalKMeans::Load(empty_in);
    EXPECT_TRUE(created.empty());
    created.Create(all.subspan(0, 2));
    EXPECT_TRUE(created.words() == original.words());
}

TEST(IncrementalKMeans, SameSeedSameWordsAndSaveLoadContinuesIdentically) {
    const auto stream = Stream(12, 30, 15, 6, 4, 15);
    const std::span<const FeatureMatrix> all(stream);
    for (auto rule : {UpdateRule::kRecluster, UpdateRule::kSequential, UpdateRule::kSummary}) {
        IncrementalKMeansParams params;
        params.max_words = 40;  // grows after the first view: uses the generator
        params.rule = rule;
        IncrementalKMeans a(params), b(params);
        a.Create(all.subspan(0, 1));
        b.Create(all.subspan(0, 1));
        UpdateBoth(a, b, all, 1, 6);
        EXPECT_TRUE(a.words() == b.words());
        ByteWriter out;
        a.Save(out);
        ByteReader in(out.bytes(), "test");
        IncrementalKMeans loaded = IncrementalKMeans::Load(in);
        in.ExpectEnd();
        EXPECT_TRUE(loaded.words() == a.words());
        EXPECT_EQ(loaded.counts(), a.counts());
        UpdateBoth(a, loaded, all, 6, stream.size());
        EXPECT_TRUE(loaded.words() == a.words());
        EXPECT_EQ(loaded.counts(), a.counts());
    }
}

TEST(IncrementalKMeans, SummaryReadsOnlyTheNewViewsAndKeepsEveryFeatureCounted) {
    const auto stream = Stream(10, 30, 8, 6, 5, 3);
    const std::span<const FeatureMatrix> all(stream);
    IncrementalKMeansParams params;
    params.max_words = 20;
    params.rule = UpdateRule::kSummary;
    IncrementalKMeans with(params), without(params);
    with.Create(all.subspan(0, 1));
    without.Create(all.subspan(0, 1));
    for (std::size_t v = 1; v < stream.size(); ++v) {
        with.Update(all.subspan(0, v), all.subspan(v, 1));     // given the earlier views
        without.Update(all.subspan(v, 0), all.subspan(v, 1));  // no earlier views given
        std::int64_t total = 0;
        for (auto c : without.counts()) total += c;
        EXPECT_EQ(total, 30 * static_cast<std::int64_t>(v + 1));
    }
    EXPECT_TRUE(with.words() == without.words());
    EXPECT_EQ(with.counts(), without.counts());
    // Each word is the weighted mean of what it absorbed: within the data's bounding box.
    const FeatureMatrix data = StackAll(stream);
    for (Eigen::Index j = 0; j < without.words().rows(); ++j) {
        EXPECT_TRUE((without.words().row(j).array() >= data.colwise().minCoeff().array()).all());
        EXPECT_TRUE((without.words().row(j).array() <= data.colwise().maxCoeff().array()).all());
    }
}

TEST(IncrementalKMeans, BoundedReclustersSmallCategoriesAndSummarisesLargeOnes) {
    const auto stream = Stream(12, 30, 8, 6, 6, 4);
    const std::span<const FeatureMatrix> all(stream);
    IncrementalKMeansParams params;
    params.max_words = 20;
    params.recluster_features = 150;  // views 1-5 re-cluster (<= 150 features), 6-12 summarise
    IncrementalKMeansParams recluster = params, summary = params, bounded = params;
    recluster.rule = UpdateRule::kRecluster;
    summary.rule = UpdateRule::kSummary;
    bounded.rule = UpdateRule::kBounded;
    IncrementalKMeans a(recluster), b(bounded);
    a.Create(all.subspan(0, 1));
    b.Create(all.subspan(0, 1));
    for (std::size_t v = 1; v < 5; ++v) {
        UpdateBoth(a, b, all, v, v + 1);
        EXPECT_TRUE(a.words() == b.words()) << v;
        EXPECT_EQ(a.counts(), b.counts()) << v;
    }
    // 150 features absorbed: the next view of 30 is past the budget, so it reads no earlier view.
    EXPECT_FALSE(b.ReadsEarlier(30));
    EXPECT_TRUE(b.ReadsEarlier(0));
    EXPECT_TRUE(a.ReadsEarlier(30));
    IncrementalKMeans fresh(summary);
    EXPECT_TRUE(fresh.ReadsEarlier(30));  // empty: the first update creates it from everything
    fresh.Create(all.subspan(0, 1));
    EXPECT_FALSE(fresh.ReadsEarlier(30));
    // Beyond the budget: a summary update of the same state (the same words and counts).
    ByteWriter saved;
    b.Save(saved);
    ByteReader in(saved.bytes(), "bounded");
    IncrementalKMeans loaded = IncrementalKMeans::Load(in);  // version 2: keeps the budget
    in.ExpectEnd();
    EXPECT_EQ(loaded.params().recluster_features, 150);
    EXPECT_EQ(loaded.params().rule, UpdateRule::kBounded);
    UpdateBoth(a, b, all, 5, stream.size());
    for (std::size_t v = 5; v < stream.size(); ++v)
        loaded.Update(all.subspan(0, v), all.subspan(v, 1));
    EXPECT_TRUE(loaded.words() == b.words());
    EXPECT_EQ(loaded.counts(), b.counts());
    EXPECT_FALSE(a.words() == b.words());  // re-clustering 360 features moves more words
    // With the budget spent at once, bounded is summary.
    IncrementalKMeansParams spent = bounded;
    spent.recluster_features = 1;
    IncrementalKMeans c(spent), d(summary);
    c.Create(all.subspan(0, 1));
    d.Create(all.subspan(0, 1));
    UpdateBoth(c, d, all, 1, stream.size());
    EXPECT_TRUE(c.words() == d.words());
    std::int64_t total = 0;
    for (auto n : b.counts()) total += n;
    EXPECT_EQ(total, 30 * 12);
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
