#include "oe3d/core/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

namespace oe3d {
namespace {

TEST(Rng, SameSeedSameSequence) {
    Rng a(42), b(42), c(43);
    bool differs = false;
    for (int i = 0; i < 1000; ++i) {
        const auto x = a.Next();
        EXPECT_EQ(x, b.Next());
        differs |= x != c.Next();
    }
    EXPECT_TRUE(differs);
}

TEST(Rng, KnownFirstValueIsStable) {
    // Pinned so that a change of generator (which would change every seeded result) is seen.
    Rng rng(0);
    EXPECT_EQ(rng.Next(), 0x99ec5f36cb75f2b4ULL);
}

TEST(Rng, BelowIsInRangeAndRoughlyUniform) {
    Rng rng(7);
    std::vector<int> counts(10, 0);
    for (int i = 0; i < 100000; ++i) {
        const auto v = rng.Below(10);
        ASSERT_LT(v, 10u);
        ++counts[v];
    }
    for (int c : counts) EXPECT_NEAR(c, 10000, 500);
}

TEST(Rng, UniformInUnitInterval) {
    Rng rng(3);
    double sum = 0;
    for (int i = 0; i < 100000; ++i) {
        const double u = rng.Uniform();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        sum += u;
    }
    EXPECT_NEAR(sum / 100000, 0.5, 0.01);
}

TEST(Rng, ForkDependsOnSeedAndStreamOnly) {
    Rng a(5);
    Rng b(5);
    b.Next();  // position does not matter
    EXPECT_EQ(a.Fork(3).Next(), b.Fork(3).Next());
    EXPECT_NE(a.Fork(3).Next(), a.Fork(4).Next());
}

TEST(Rng, ShuffleIsAPermutationAndSeeded) {
    std::vector<int> v(100), w;
    std::iota(v.begin(), v.end(), 0);
    w = v;
    Rng(9).Shuffle(std::span<int>(v));
    Rng(9).Shuffle(std::span<int>(w));
    EXPECT_EQ(v, w);
    std::vector<int> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < 100; ++i) EXPECT_EQ(sorted[i], i);
}

TEST(Rng, StateRoundTrip) {
    Rng a(11);
    a.Next();
    Rng b(0);
    b.SetState(a.State());
    EXPECT_EQ(a.Next(), b.Next());
}

}  // namespace
}  // namespace oe3d
