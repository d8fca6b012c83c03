#include "oe3d/features/colour.h"

#include <gtest/gtest.h>

namespace oe3d::features {
namespace {

int Bin(int h, int s, int v) { return (h * kSaturationBins + s) * kValueBins + v; }

TEST(Colour, BinsOfKnownColours) {
    EXPECT_EQ(ColourBin({255, 0, 0}), Bin(0, 2, 2));      // red: hue 0
    EXPECT_EQ(ColourBin({0, 255, 0}), Bin(2, 2, 2));      // green: hue 120 -> 120 / 45 = 2
    EXPECT_EQ(ColourBin({0, 0, 255}), Bin(5, 2, 2));      // blue: hue 240 -> 5
    EXPECT_EQ(ColourBin({255, 0, 255}), Bin(6, 2, 2));    // magenta: hue 300 -> 6
    EXPECT_EQ(ColourBin({255, 0, 32}), Bin(7, 2, 2));     // hue 352.5 -> 7
    EXPECT_EQ(ColourBin({0, 0, 0}), Bin(0, 0, 0));        // black
    EXPECT_EQ(ColourBin({255, 255, 255}), Bin(0, 0, 2));  // white: grey, full value
    EXPECT_EQ(ColourBin({128, 128, 128}), Bin(0, 0, 1));  // mid grey: value 0.502
    EXPECT_EQ(ColourBin({100, 50, 50}), Bin(0, 1, 1));    // s = 0.5, v = 0.39
}

TEST(Colour, HistogramSumsToOneAndIsEmptyWithoutColour) {
    io::PointCloud cloud;
    cloud.points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
    EXPECT_EQ(ColourHistogram(cloud).size(), 0);
    cloud.colours = {{{255, 0, 0}}, {{255, 0, 0}}, {{0, 0, 255}}, {{255, 255, 255}}};
    const Vector histogram = ColourHistogram(cloud);
    ASSERT_EQ(histogram.size(), kColourBins);
    EXPECT_FLOAT_EQ(histogram.sum(), 1.0f);
    EXPECT_FLOAT_EQ(histogram(Bin(0, 2, 2)), 0.5f);
    EXPECT_FLOAT_EQ(histogram(Bin(5, 2, 2)), 0.25f);
    EXPECT_FLOAT_EQ(histogram(Bin(0, 0, 2)), 0.25f);
}

TEST(Colour, SingleColourCloudIsOneHot) {
    // A synthetic cloud of one colour: all the mass in that colour's bin, nothing elsewhere.
    io::PointCloud cloud;
    for (int i = 0; i < 500; ++i) {
        cloud.points.emplace_back(0.001f * static_cast<float>(i), 0.0f, 0.5f);
        cloud.colours.push_back({{30, 200, 90}});
    }
    const Vector histogram = ColourHistogram(cloud);
    ASSERT_EQ(histogram.size(), kColourBins);
    const int bin = ColourBin({30, 200, 90});  // hue 138: bin 3, s 0.85: 2, v 0.78: 2
    EXPECT_EQ(bin, Bin(3, 2, 2));
    for (int b = 0; b < kColourBins; ++b) EXPECT_EQ(histogram(b), b == bin ? 1.0f : 0.0f) << b;
}

}  // namespace
}  // namespace oe3d::features
