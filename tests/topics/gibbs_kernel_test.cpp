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
#else
TEST(GibbsKernel, Avx512PathGivesTheScalarBits) {
    GTEST_SKIP() << "built without AVX-512 (configure with -DOE3D_NATIVE=ON on such a CPU)";
}
#endif

}  // namespace
}  // namespace oe3d::topics::internal
