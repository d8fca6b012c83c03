// The sampler kernel (private header of the topics module): its draws follow the exact
// collapsed conditional, and the AVX-512 path gives the scalar path's bits.
#include "gibbs_kernel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "oe3d/core/random.h"

namespace oe3d::topics::internal {
namespace {

struct Counts {
    int topics = 0;
    int padded = 0;
    std::vector<std::int32_t> doc, word;
    std::vector<float> inv;
};

Counts RandomCounts(int topics, Rng& rng) {
    Counts c;
    c.topics = topics;
    c.padded = (topics + kLanes - 1) / kLanes * kLanes;
    c.doc.assign(c.padded, 0);
    c.word.assign(c.padded, 0);
    c.inv.assign(c.padded, 0.0f);
    for (int k = 0; k < topics; ++k) {
        c.doc[k] =
            static_cast<std::int32_t>(rng.Below(5)) * static_cast<std::int32_t>(rng.Below(4));
        c.word[k] = static_cast<std::int32_t>(rng.Below(300));
        c.inv[k] = 1.0f / (static_cast<float>(rng.Below(20000)) + 9.0f);
    }
    return c;
}

TEST(GibbsKernel, DrawsFollowTheCollapsedConditional) {
    Rng rng(1);
    const Counts c = RandomCounts(70, rng);
    const float alpha = 1.0f, beta = 0.1f;
    std::vector<double> p(70);
    double total = 0.0;
    for (int k = 0; k < 70; ++k) {
        p[k] = (c.doc[k] + 1.0) * (c.word[k] + 0.1) * c.inv[k];
        total += p[k];
    }
    std::vector<int> hits(70, 0);
    std::vector<float> scratch(c.padded);
    const int draws = 400000;
    for (int i = 0; i < draws; ++i) {
        ++hits[SampleTopic(c.doc.data(), c.word.data(), c.inv.data(), c.padded, 70, alpha, beta,
                           rng.Uniform(), scratch.data())];
    }
    // Pearson's chi-squared against the exact probabilities; 69 degrees of freedom: the 99.9%
    // quantile is about 112.
    double chi2 = 0.0;
    for (int k = 0; k < 70; ++k) {
        const double expected = draws * p[k] / total;
        chi2 += (hits[k] - expected) * (hits[k] - expected) / expected;
    }
    EXPECT_LT(chi2, 112.0);
}

TEST(GibbsKernel, EdgesOfTheUnitIntervalStayInRange) {
    Rng rng(2);
    for (int topics : {1, 15, 16, 17, 70}) {
        const Counts c = RandomCounts(topics, rng);
        std::vector<float> scratch(c.padded);
        EXPECT_EQ(SampleTopicScalar(c.doc.data(), c.word.data(), c.inv.data(), c.padded, topics,
                                    1.0f, 0.1f, 0.0, scratch.data()),
                  0);
        const int last =
            SampleTopicScalar(c.doc.data(), c.word.data(), c.inv.data(), c.padded, topics, 1.0f,
                              0.1f, std::nextafter(1.0, 0.0), scratch.data());
        EXPECT_EQ(last, topics - 1);
    }
}

#if defined(__AVX512F__)
TEST(GibbsKernel, Avx512PathGivesTheScalarBits) {
    Rng rng(3);
    for (int topics : {1, 7, 16, 33, 70, 200}) {
        for (int trial = 0; trial < 2000; ++trial) {
            const Counts c = RandomCounts(topics, rng);
            const double u = rng.Uniform();
            std::vector<float> s1(c.padded), s2(c.padded);
            const int a = SampleTopicScalar(c.doc.data(), c.word.data(), c.inv.data(), c.padded,
                                            topics, 1.0f, 0.1f, u, s1.data());
            const int b = SampleTopicAvx512(c.doc.data(), c.word.data(), c.inv.data(), c.padded,
                                            topics, 1.0f, 0.1f, u, s2.data());
            ASSERT_EQ(a, b) << topics << " topics, trial " << trial;
            ASSERT_EQ(s1, s2) << "cumulative sums differ";
        }
    }
}

// A random but consistent sampler state: tokens of one document over `words` words, with the
// global counts of other (virtual) documents added on top.
struct State {
    int topics = 0, padded = 0, words = 0;
    std::vector<std::int32_t> word_topic, topic, doc, token_words, token_topics;
    std::vector<float> inv, table;
    GlobalCounts Counts() {
        GlobalCounts g;
        g.word_topic = word_topic.data();
        g.topic = topic.data();
        g.inv = inv.data();
        g.inverse_table = table.data();
        g.padded = padded;
        g.topics = topics;
        g.alpha = 1.0f;
        g.beta = 0.1f;
        g.v_beta = static_cast<float>(words) * 0.1f;
        return g;
    }
};

State RandomState(int topics, int words, int tokens, Rng& rng) {
    State s;
    s.topics = topics;
    s.padded = (topics + kLanes - 1) / kLanes * kLanes;
    s.words = words;
    s.word_topic.assign(static_cast<std::size_t>(words * s.padded), 0);
    s.topic.assign(s.padded, 0);
    s.doc.assign(s.padded, 0);
    s.inv.assign(s.padded, 0.0f);
    for (int i = 0; i < 20 * tokens; ++i) {  // other documents' tokens
        const auto w = static_cast<int>(rng.Below(static_cast<std::uint64_t>(words)));
        const auto k = static_cast<int>(rng.Below(static_cast<std::uint64_t>(topics)));
        ++s.word_topic[w * s.padded + k];
        ++s.topic[k];
    }
    for (int i = 0; i < tokens; ++i) {
        const auto w = static_cast<int>(rng.Below(static_cast<std::uint64_t>(words)));
        s.token_words.push_back(w);
        // Half the tokens are new (topic -1, not counted yet).
        const int k = rng.Below(2) == 0
                          ? -1
                          : static_cast<int>(rng.Below(static_cast<std::uint64_t>(topics)));
        s.token_topics.push_back(k);
        if (k >= 0) {
            ++s.word_topic[w * s.padded + k];
            ++s.topic[k];
            ++s.doc[k];
        }
    }
    const float v_beta = static_cast<float>(words) * 0.1f;
    for (int k = 0; k < topics; ++k) s.inv[k] = InverseCount(s.topic[k], v_beta);
    for (int c = 0; c <= 21 * tokens; ++c) s.table.push_back(InverseCount(c, v_beta));
    return s;
}

TEST(GibbsKernel, RegisterSweepGivesTheScalarSweepsBits) {
    Rng rng(4);
    for (int topics : {3, 16, 20, 70, 128}) {
        for (int trial = 0; trial < 5; ++trial) {
            State a = RandomState(topics, 90, 77, rng);
            State b = a;
            Rng ra(trial), rb(trial);
            std::vector<float> scratch(a.padded);
            SweepDocumentScalar(a.Counts(), a.doc.data(), a.token_words.data(),
                                a.token_topics.data(), a.token_words.size(), 6, ra, scratch.data());
            SweepDocument(b.Counts(), b.doc.data(), b.token_words.data(), b.token_topics.data(),
                          b.token_words.size(), 6, rb, scratch.data());
            ASSERT_EQ(a.token_topics, b.token_topics) << topics << " topics";
            ASSERT_EQ(a.doc, b.doc);
            ASSERT_EQ(a.word_topic, b.word_topic);
            ASSERT_EQ(a.topic, b.topic);
            ASSERT_EQ(a.inv, b.inv);
            ASSERT_EQ(ra.State(), rb.State());
        }
    }
}
#else
TEST(GibbsKernel, Avx512PathGivesTheScalarBits) {
    GTEST_SKIP() << "built without AVX-512 (configure with -DOE3D_NATIVE=ON on such a CPU)";
}
#endif

}  // namespace
}  // namespace oe3d::topics::internal
