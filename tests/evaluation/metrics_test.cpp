#include "oe3d/evaluation/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "oe3d/core/error.h"

namespace oe3d::evaluation {
namespace {

TEST(Metrics, MeanAndSampleStd) {
    const std::vector<double> values = {1, 2, 3, 4};
    const auto s = Summarize(values);
    EXPECT_DOUBLE_EQ(s.mean, 2.5);
    EXPECT_NEAR(s.std, std::sqrt(5.0 / 3.0), 1e-12);  // squares 2.25 + .25 + .25 + 2.25 = 5
    EXPECT_DOUBLE_EQ(Summarize(std::vector<double>{7}).std, 0.0);
    EXPECT_DOUBLE_EQ(Summarize(std::vector<double>{}).mean, 0.0);
}

TEST(Metrics, ConfusionMatrixOnHandMadeAnswers) {
    // truth 0: answers 0, 0, 1      -> 2/3
    // truth 1: answers 1, unknown    -> 1/2
    // truth 2: never asked           -> 0
    ConfusionMatrix m(3);
    m.Add(0, 0);
    m.Add(0, 0);
    m.Add(0, 1);
    m.Add(1, 1);
    m.Add(1, ConfusionMatrix::kUnknownAnswer);
    EXPECT_EQ(m.Total(), 5);
    EXPECT_EQ(m.Correct(), 3);
    EXPECT_DOUBLE_EQ(m.Accuracy(), 0.6);
    EXPECT_EQ(m.count(0, 1), 1);
    EXPECT_EQ(m.count(1, 3), 1);  // the unknown column
    const auto per = m.PerCategoryAccuracy();
    EXPECT_DOUBLE_EQ(per[0], 2.0 / 3.0);
    EXPECT_DOUBLE_EQ(per[1], 0.5);
    EXPECT_DOUBLE_EQ(per[2], 0.0);
    ConfusionMatrix other(3);
    other.Add(2, 2);
    m.Merge(other);
    EXPECT_EQ(m.Correct(), 4);
    EXPECT_THROW(m.Add(3, 0), InvalidArgument);
    EXPECT_THROW(m.Merge(ConfusionMatrix(2)), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::evaluation
