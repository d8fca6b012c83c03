#include "oe3d/topics/lda.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"

namespace oe3d::topics {
namespace {

// Griffiths and Steyvers (2004), "Finding scientific topics": 10 topics over a 5 x 5 grid of
// words, 5 horizontal and 5 vertical bars, each uniform over its 5 words.
FeatureMatrix BarTopics() {
    FeatureMatrix topics = FeatureMatrix::Zero(10, 25);
    for (int bar = 0; bar < 5; ++bar) {
        for (int i = 0; i < 5; ++i) {
            topics(bar, bar * 5 + i) = 0.2f;      // row `bar`
            topics(5 + bar, i * 5 + bar) = 0.2f;  // column `bar`
        }
    }
    return topics;
}

int Draw(const Eigen::VectorXd& p, Rng& rng) {
    double u = rng.Uniform() * p.sum();
    for (int k = 0; k < p.size(); ++k) {
        u -= p[k];
        if (u < 0) return k;
    }
    return static_cast<int>(p.size()) - 1;
}

// Documents drawn from the generative model: theta ~ Dirichlet(1) (normalised exponentials).
std::vector<std::vector<int>> BarCorpus(int documents, int length, std::uint64_t seed) {
    const FeatureMatrix topics = BarTopics();
    Rng rng(seed);
    std::vector<std::vector<int>> corpus;
    for (int d = 0; d < documents; ++d) {
        Eigen::VectorXd theta(10);
        for (int k = 0; k < 10; ++k) theta[k] = -std::log(1.0 - rng.Uniform());
        std::vector<int> doc;
        for (int i = 0; i < length; ++i) {
            const int z = Draw(theta, rng);
            doc.push_back(Draw(topics.row(z).transpose().cast<double>(), rng));
        }
        corpus.push_back(doc);
    }
    return corpus;
}

// For each true topic, the cosine similarity to its best-matching learned topic; and whether
// the best matches form a one-to-one assignment.
struct Match {
    double mean_cosine = 0.0;
    double min_cosine = 1.0;
    bool one_to_one = true;
    std::vector<int> best;
};

Match MatchTopics(const FeatureMatrix& truth, const FeatureMatrix& learned) {
    Match match;
    std::vector<int> used(static_cast<std::size_t>(learned.rows()), 0);
    for (Eigen::Index t = 0; t < truth.rows(); ++t) {
        double best = -1.0;
        int best_k = 0;
        for (Eigen::Index k = 0; k < learned.rows(); ++k) {
            const double c =
                truth.row(t).cast<double>().dot(learned.row(k).cast<double>()) /
                (truth.row(t).cast<double>().norm() * learned.row(k).cast<double>().norm());
            if (c > best) {
                best = c;
                best_k = static_cast<int>(k);
            }
        }
        match.best.push_back(best_k);
        match.one_to_one = match.one_to_one && used[best_k]++ == 0;
        match.mean_cosine += best / static_cast<double>(truth.rows());
        match.min_cosine = std::min(match.min_cosine, best);
    }
    return match;
}

LdaParams BarParams() {
    LdaParams params;
    params.words = 25;
    params.topics = 10;
    params.alpha = 1.0;
    params.beta = 0.1;
    params.gibbs_iterations = 20;
    params.rejuvenation_tokens = 500;
    params.seed = 7;
    return params;
}

TEST(Lda, RecoversTheBarTopics) {
    const auto corpus = BarCorpus(400, 100, 11);
    // Batch use: documents only initialised (G = 0, R = 0), then full sweeps.
    LdaParams params = BarParams();
    params.gibbs_iterations = 0;
    params.rejuvenation_tokens = 0;
    Lda lda(params);
    lda.AddDocuments(corpus);
    lda.Sweep(300);
    ASSERT_EQ(lda.CheckInvariants(), "");
    const Match swept = MatchTopics(BarTopics(), lda.Phi());
    RecordProperty("batch_mean_cosine", std::to_string(swept.mean_cosine));
    // Every bar is found, each by its own topic (measured: mean 0.997, min 0.994).
    EXPECT_GT(swept.mean_cosine, 0.99);
    EXPECT_GT(swept.min_cosine, 0.98);
    EXPECT_TRUE(swept.one_to_one);

    // Fold-in: a document of bar 3's words only is explained by bar 3's topic.
    std::vector<int> bar3{15, 16, 17, 18, 19, 15, 16, 17, 18, 19, 15, 16, 17, 18, 19, 17, 18, 19};
    Rng rng(3);
    const Vector theta = lda.Infer(bar3, rng);
    EXPECT_NEAR(theta.sum(), 1.0f, 1e-5f);
    Eigen::Index top = 0;
    theta.maxCoeff(&top);
    EXPECT_EQ(top, swept.best[3]);
    EXPECT_GT(theta[top], 0.5f);  // (18 + 1) / (18 + 10) at best
    // Most probable topic of a bar-3 word (shared with one column bar): one of the two bars.
    const auto most_probable = lda.MostProbableTopic();
    const int word = 17;  // row 3, column 2
    EXPECT_TRUE(most_probable[word] == swept.best[3] || most_probable[word] == swept.best[7]);
}

TEST(Lda, IncrementalSamplerAloneFindsMostOfTheBars) {
    // No batch phase: each document sampled G = 20 times on arrival, then R = 4000 earlier
    // tokens re-sampled (about 40 re-samples per token over the stream). A uniform topic scores
    // a cosine of 0.447 against a bar; a batch sampler with as few sweeps reaches about 0.9.
    LdaParams params = BarParams();
    params.rejuvenation_tokens = 4000;
    Lda lda(params);
    lda.AddDocuments(BarCorpus(400, 100, 11));
    ASSERT_EQ(lda.CheckInvariants(), "");
    const Match match = MatchTopics(BarTopics(), lda.Phi());
    RecordProperty("incremental_mean_cosine", std::to_string(match.mean_cosine));
    EXPECT_GT(match.mean_cosine, 0.80);  // measured 0.84 (seed 7), 0.88-0.93 (seeds 1-2)
}

TEST(Lda, CountInvariantsHoldAfterEveryOperation) {
    const auto corpus = BarCorpus(60, 30, 5);
    LdaParams params = BarParams();
    params.gibbs_iterations = 3;
    params.rejuvenation_tokens = 50;
    Lda lda(params);
    std::vector<DocumentId> ids;
    for (const auto& doc : corpus) {
        ids.push_back(lda.AddDocument(doc));
        ASSERT_EQ(lda.CheckInvariants(), "") << "after document " << ids.back();
    }
    for (int sweep = 0; sweep < 5; ++sweep) {
        lda.Sweep(1);
        ASSERT_EQ(lda.CheckInvariants(), "") << "after sweep " << sweep;
    }
    lda.AddDocument(std::vector<int>{});  // an empty document is allowed
    ASSERT_EQ(lda.CheckInvariants(), "");
    std::vector<DocumentId> forget{ids[3], ids[10], ids[11], ids[59]};
    lda.RemoveDocuments(forget);
    ASSERT_EQ(lda.CheckInvariants(), "");
    EXPECT_EQ(lda.NumDocuments(), 57);
    EXPECT_FALSE(lda.Contains(ids[10]));
    EXPECT_TRUE(lda.Contains(ids[12]));
    EXPECT_EQ(lda.NumTokens(), 56 * 30);
    lda.Sweep(2);
    ASSERT_EQ(lda.CheckInvariants(), "");
    // Unknown id: nothing is removed.
    std::vector<DocumentId> unknown{ids[0], ids[3]};
    EXPECT_THROW(lda.RemoveDocuments(unknown), InvalidArgument);
    EXPECT_EQ(lda.NumDocuments(), 57);
    // Removing everything leaves zero counts.
    const auto all = lda.DocumentIds();
    lda.RemoveDocuments(all);
    EXPECT_EQ(lda.NumTokens(), 0);
    ASSERT_EQ(lda.CheckInvariants(), "");
}

TEST(Lda, PhiAndThetaAreTheDefinedEstimates) {
    const auto corpus = BarCorpus(30, 40, 9);
    Lda lda(BarParams());
    const auto ids = lda.AddDocuments(corpus);
    const FeatureMatrix phi = lda.Phi();
    const auto counts = lda.WordTopicCounts();
    std::vector<int> topic_totals(10, 0);
    for (int w = 0; w < 25; ++w) {
        for (int k = 0; k < 10; ++k) topic_totals[k] += counts[w * 10 + k];
    }
    for (int k = 0; k < 10; ++k) {
        EXPECT_NEAR(phi.row(k).sum(), 1.0f, 1e-5f);
        for (int w = 0; w < 25; ++w) {
            const double expected = (counts[w * 10 + k] + 0.1) / (topic_totals[k] + 2.5);
            EXPECT_NEAR(phi(k, w), expected, 1e-6);
        }
    }
    const auto doc_counts = lda.TopicCounts(ids[4]);
    const auto token_topics = lda.TokenTopics(ids[4]);
    ASSERT_EQ(token_topics.size(), 40u);
    std::vector<int> recount(10, 0);
    for (int k : token_topics) ++recount[k];
    EXPECT_EQ(recount, doc_counts);
    const Vector theta = lda.Theta(ids[4]);
    for (int k = 0; k < 10; ++k) EXPECT_NEAR(theta[k], (doc_counts[k] + 1.0) / 50.0, 1e-6);
}

TEST(Lda, SameSeedIsBitIdenticalAndSeedsDiffer) {
    const auto corpus = BarCorpus(50, 40, 2);
    Lda a(BarParams()), b(BarParams());
    a.AddDocuments(corpus);
    b.AddDocuments(corpus);
    a.Sweep(3);
    b.Sweep(3);
    EXPECT_TRUE(a.Phi() == b.Phi());
    EXPECT_EQ(a.WordTopicCounts(), b.WordTopicCounts());
    for (DocumentId id : a.DocumentIds()) EXPECT_EQ(a.TokenTopics(id), b.TokenTopics(id));
    LdaParams other = BarParams();
    other.seed = 8;
    Lda c(other);
    c.AddDocuments(corpus);
    c.Sweep(3);
    EXPECT_FALSE(c.WordTopicCounts() == a.WordTopicCounts());
    // Inference is a function of the model and the caller's generator only.
    Rng r1(4), r2(4);
    EXPECT_TRUE(a.Infer(corpus[0], r1) == a.Infer(corpus[0], r2));
}

TEST(Lda, SaveLoadContinuesBitForBit) {
    const auto corpus = BarCorpus(40, 30, 6);
    Lda lda(BarParams());
    const auto ids = lda.AddDocuments(std::span(corpus).subspan(0, 30));
    lda.RemoveDocument(ids[2]);
    ByteWriter out;
    lda.Save(out);
    ByteReader in(out.bytes(), "test lda");
    Lda loaded = Lda::Load(in);
    in.ExpectEnd();
    ASSERT_EQ(loaded.CheckInvariants(), "");
    EXPECT_EQ(loaded.DocumentIds(), lda.DocumentIds());
    EXPECT_TRUE(loaded.Phi() == lda.Phi());
    for (std::size_t d = 30; d < corpus.size(); ++d) {
        EXPECT_EQ(lda.AddDocument(corpus[d]), loaded.AddDocument(corpus[d]));
    }
    lda.Sweep(2);
    loaded.Sweep(2);
    EXPECT_EQ(loaded.WordTopicCounts(), lda.WordTopicCounts());
    for (DocumentId id : lda.DocumentIds()) EXPECT_EQ(loaded.TokenTopics(id), lda.TokenTopics(id));
    ByteWriter again;
    loaded.Save(again);
    ByteWriter original;
    lda.Save(original);
    EXPECT_EQ(again.bytes(), original.bytes());
}

TEST(Lda, CorruptStatesAreFormatErrors) {
    Lda lda(BarParams());
    lda.AddDocuments(BarCorpus(5, 10, 1));
    ByteWriter out;
    lda.Save(out);
    const auto bytes = out.bytes();
    for (std::size_t cut : {std::size_t{2}, std::size_t{20}, bytes.size() / 2, bytes.size() - 1}) {
        const std::span<const std::uint8_t> prefix(bytes.data(), cut);
        ByteReader in(prefix, "cut");
        EXPECT_THROW(Lda::Load(in), FormatError) << cut;
    }
    // A topic index out of range (the last token topic sits 36 bytes before the end: the
    // generator state is an 8-byte length and 4 words).
    auto bad = bytes;
    const std::size_t last_topic = bad.size() - 8 - 32 - 4;
    bad[last_topic] = 0x7f;
    ByteReader in(bad, "bad topic");
    EXPECT_THROW(Lda::Load(in), FormatError);
    ByteWriter other;
    other.Header("OEIK", 1);
    ByteReader wrong(other.bytes(), "wrong tag");
    EXPECT_THROW(Lda::Load(wrong), FormatError);
}

TEST(Lda, BadParamsAndWordsAreInvalidArguments) {
    auto expect_bad = [](auto change) {
        LdaParams params;
        change(params);
        EXPECT_THROW(Lda{params}, InvalidArgument);
    };
    expect_bad([](LdaParams& p) { p.words = 0; });
    expect_bad([](LdaParams& p) { p.topics = 0; });
    expect_bad([](LdaParams& p) { p.alpha = 0.0; });
    expect_bad([](LdaParams& p) { p.beta = -1.0; });
    expect_bad([](LdaParams& p) { p.beta = std::nan(""); });
    expect_bad([](LdaParams& p) { p.gibbs_iterations = -1; });
    expect_bad([](LdaParams& p) { p.rejuvenation_tokens = -1; });
    Lda lda(BarParams());
    EXPECT_THROW(lda.AddDocument(std::vector<int>{1, 25}), InvalidArgument);
    EXPECT_THROW(lda.AddDocument(std::vector<int>{-1}), InvalidArgument);
    EXPECT_EQ(lda.NumDocuments(), 0);
    EXPECT_THROW(lda.Theta(12), InvalidArgument);
    EXPECT_THROW(lda.Sweep(-1), InvalidArgument);
    Rng rng(1);
    EXPECT_THROW(lda.Infer(std::vector<int>{30}, rng), InvalidArgument);
}

TEST(TopicVectors, AreNormalisedPhiWeightedWords) {
    FeatureMatrix phi(2, 3);
    phi << 0.5f, 0.5f, 0.0f, 0.1f, 0.2f, 0.7f;
    FeatureMatrix words(3, 2);
    words << 1.0f, 0.0f, 0.0f, 1.0f, 2.0f, 2.0f;
    const FeatureMatrix z = TopicVectors(phi, words);
    EXPECT_NEAR(z(0, 0), 0.5f, 1e-6f);
    EXPECT_NEAR(z(0, 1), 0.5f, 1e-6f);
    // Row 1 before normalising: (0.1 + 1.4, 0.2 + 1.4) = (1.5, 1.6).
    EXPECT_NEAR(z(1, 0), 1.5f / 3.1f, 1e-6f);
    EXPECT_NEAR(z(1, 1), 1.6f / 3.1f, 1e-6f);
    EXPECT_THROW(TopicVectors(phi, FeatureMatrix(2, 2)), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::topics
