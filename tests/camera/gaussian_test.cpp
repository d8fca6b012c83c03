// The depth camera's normal draws (src/camera/gaussian.h, the ziggurat) against the normal
// distribution: moments and tail shares of 2e6 draws, each within 5 standard errors, at
// thresholds on both sides of the ziggurat's tail start (3.44).
#include "gaussian.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace oe3d::camera::detail {
namespace {

TEST(Gaussian, DrawsAreStandardNormal) {
    constexpr int kDraws = 2000000;
    Gaussian gaussian(17);
    const std::vector<double> thresholds = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.4, 3.5, 3.8, 4.2};
    std::vector<long> beyond(thresholds.size(), 0);
    double sum = 0.0;
    double squares = 0.0;
    double fourth = 0.0;
    long negative = 0;
    for (int i = 0; i < kDraws; ++i) {
        const double x = gaussian.Next();
        ASSERT_TRUE(std::isfinite(x));
        sum += x;
        squares += x * x;
        fourth += x * x * x * x;
        negative += x < 0.0 ? 1 : 0;
        for (std::size_t t = 0; t < thresholds.size(); ++t) {
            if (std::abs(x) > thresholds[t]) ++beyond[t];
        }
    }
    const double n = kDraws;
    EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
    EXPECT_NEAR(squares / n, 1.0, 5.0 * std::sqrt(2.0 / n));
    EXPECT_NEAR(fourth / n, 3.0, 5.0 * std::sqrt(96.0 / n));
    EXPECT_NEAR(static_cast<double>(negative) / n, 0.5, 5.0 * 0.5 / std::sqrt(n));
    for (std::size_t t = 0; t < thresholds.size(); ++t) {
        const double p = std::erfc(thresholds[t] / std::sqrt(2.0));
        EXPECT_NEAR(static_cast<double>(beyond[t]), n * p, 5.0 * std::sqrt(n * p * (1 - p)) + 1)
            << "|x| > " << thresholds[t];
    }
}

TEST(Gaussian, TheSameSeedGivesTheSameDraws) {
    Gaussian a(5);
    Gaussian b(5);
    Gaussian c(6);
    int differ = 0;
    for (int i = 0; i < 1000; ++i) {
        const double x = a.Next();
        EXPECT_EQ(x, b.Next());
        differ += x != c.Next() ? 1 : 0;
    }
    EXPECT_GT(differ, 990);
}

}  // namespace
}  // namespace oe3d::camera::detail
