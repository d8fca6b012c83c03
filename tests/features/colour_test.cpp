#include "oe3d/features/colour.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "oe3d/core/error.h"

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

// The bin of (a, b, c) under bins (A, B, C).
int Bin3(std::array<int, 3> bin, std::array<int, 3> bins) {
    return (bin[0] * bins[1] + bin[1]) * bins[2] + bin[2];
}

TEST(Colour, DefaultParamsAreTodaysHsv8x3x3BitForBit) {
    const ColourParams params;
    EXPECT_EQ(params.Size(), kColourBins);
    for (int r = 0; r < 256; r += 5) {
        for (int g = 0; g < 256; g += 3) {
            for (int b = 0; b < 256; b += 7) {
                const std::array<std::uint8_t, 3> rgb = {std::uint8_t(r), std::uint8_t(g),
                                                         std::uint8_t(b)};
                ASSERT_EQ(ColourBin(rgb, params), ColourBin(rgb));
            }
        }
    }
}

TEST(Colour, HsvWithOtherBinCounts) {
    const ColourParams hsv844{ColourSpace::kHsv, {8, 4, 4}};
    EXPECT_EQ(ColourBin({255, 0, 0}, hsv844), Bin3({0, 3, 3}, hsv844.bins));    // s = v = 1
    EXPECT_EQ(ColourBin({100, 50, 50}, hsv844), Bin3({0, 2, 1}, hsv844.bins));  // s .5, v .39
    EXPECT_EQ(ColourBin({0, 0, 255}, hsv844), Bin3({5, 3, 3}, hsv844.bins));    // hue 240
    const ColourParams hsv1611{ColourSpace::kHsv, {16, 1, 1}};
    EXPECT_EQ(ColourBin({0, 255, 0}, hsv1611), 5);  // hue 120 / 22.5 = 5.33
}

TEST(Colour, RgbBinsCutEachChannelEvenly) {
    const ColourParams rgb{ColourSpace::kRgb, {4, 4, 4}};
    EXPECT_EQ(ColourBin({255, 0, 0}, rgb), Bin3({3, 0, 0}, rgb.bins));
    EXPECT_EQ(ColourBin({100, 150, 200}, rgb), Bin3({1, 2, 3}, rgb.bins));
    EXPECT_EQ(ColourBin({63, 64, 191}, rgb), Bin3({0, 1, 2}, rgb.bins));  // the bin edges
    EXPECT_EQ(ColourBin({192, 127, 128}, rgb), Bin3({3, 1, 2}, rgb.bins));
    const ColourParams rgb843{ColourSpace::kRgb, {8, 4, 3}};
    EXPECT_EQ(ColourBin({255, 255, 255}, rgb843), rgb843.Size() - 1);
    EXPECT_EQ(ColourBin({0, 0, 0}, rgb843), 0);
}

TEST(Colour, LabIsTheStandardD65Conversion) {
    // Reference values of sRGB (D65) -> CIE L*a*b* (Lindbloom's calculator, IEC 61966-2-1).
    const struct {
        std::array<std::uint8_t, 3> rgb;
        std::array<double, 3> lab;
    } known[] = {{{255, 0, 0}, {53.2408, 80.0925, 67.2032}},
                 {{0, 255, 0}, {87.7347, -86.1827, 83.1793}},
                 {{0, 0, 255}, {32.2970, 79.1875, -107.8602}},
                 {{255, 255, 255}, {100.0, 0.0, 0.0}},
                 {{0, 0, 0}, {0.0, 0.0, 0.0}},
                 {{128, 128, 128}, {53.5850, 0.0, 0.0}}};
    for (const auto& k : known) {
        const auto lab = SrgbToLab(k.rgb);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(lab[c], k.lab[c], 0.01) << int(k.rgb[0]) << c;
    }
    const ColourParams lab{ColourSpace::kLab, {4, 4, 4}};
    // L* / 25, (a* + 87) / 46.5, (b* + 108) / 50.75.
    EXPECT_EQ(ColourBin({255, 0, 0}, lab), Bin3({2, 3, 3}, lab.bins));
    EXPECT_EQ(ColourBin({0, 255, 0}, lab), Bin3({3, 0, 3}, lab.bins));
    EXPECT_EQ(ColourBin({0, 0, 255}, lab), Bin3({1, 3, 0}, lab.bins));
    EXPECT_EQ(ColourBin({255, 255, 255}, lab), Bin3({3, 1, 2}, lab.bins));
    EXPECT_EQ(ColourBin({0, 0, 0}, lab), Bin3({0, 1, 2}, lab.bins));
}

TEST(Colour, EverySrgbColourHasABinInEverySpace) {
    for (const ColourSpace space : {ColourSpace::kHsv, ColourSpace::kRgb, ColourSpace::kLab}) {
        const ColourParams params{space, {5, 7, 3}};
        for (int r = 0; r < 256; r += 15) {
            for (int g = 0; g < 256; g += 15) {
                for (int b = 0; b < 256; b += 15) {
                    const int bin =
                        ColourBin({std::uint8_t(r), std::uint8_t(g), std::uint8_t(b)}, params);
                    ASSERT_GE(bin, 0);
                    ASSERT_LT(bin, params.Size());
                }
            }
        }
    }
}

TEST(Colour, HistogramInAnotherSpaceSumsToOne) {
    io::PointCloud cloud;
    cloud.points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
    cloud.colours = {{{255, 0, 0}}, {{255, 0, 0}}, {{0, 0, 255}}, {{255, 255, 255}}};
    const ColourParams lab{ColourSpace::kLab, {4, 4, 4}};
    const Vector histogram = ColourHistogram(cloud, lab);
    ASSERT_EQ(histogram.size(), 64);
    EXPECT_FLOAT_EQ(histogram.sum(), 1.0f);
    EXPECT_FLOAT_EQ(histogram(Bin3({2, 3, 3}, lab.bins)), 0.5f);
}

TEST(Colour, ParamsTextAndValidation) {
    ColourParams params;
    EXPECT_EQ(params.BinsText(), "8x3x3");
    params.SetBins("bins", "16x4x2");
    EXPECT_EQ(params.bins, (std::array<int, 3>{16, 4, 2}));
    for (const char* bad : {"", "8x3", "8x3x3x3", "8x3x", "ax3x3", "8,3,3", "8x3x3 "}) {
        EXPECT_THROW(params.SetBins("bins", bad), InvalidArgument) << bad;
    }
    EXPECT_EQ(params.bins, (std::array<int, 3>{16, 4, 2}));
    EXPECT_EQ(ParseColourSpace("space", "lab"), ColourSpace::kLab);
    EXPECT_STREQ(ColourSpaceName(ColourSpace::kRgb), "rgb");
    EXPECT_THROW(ParseColourSpace("space", "HSV"), InvalidArgument);
    for (const std::array<int, 3> bad : {std::array<int, 3>{0, 3, 3}, {8, 65, 3}, {8, 3, -1}}) {
        EXPECT_THROW((ColourParams{ColourSpace::kHsv, bad}.Validate()), InvalidArgument);
    }
}

}  // namespace
}  // namespace oe3d::features
