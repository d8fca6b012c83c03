// FeatureParams' text form (Fields / Set), its cache key with ESF and colour settings, and
// ExtractFeatures filling ViewFeatures::esf and the chosen colour histogram (issue 12).
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/features/esf.h"
#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "test_clouds.h"
#include "test_data.h"

namespace oe3d::features {
namespace {

TEST(FeatureParamsText, FieldsAreTheAgentsNamesInOrder) {
    const FeatureParams params;
    std::vector<std::string> names;
    for (const auto& [name, value] : params.Fields()) names.push_back(name);
    EXPECT_EQ(names, (std::vector<std::string>{"voxel_size", "keypoint_mode", "normal_radius",
                                               "image_width", "support_length", "support_angle_cos",
                                               "min_points", "esf", "esf_samples", "esf_seed",
                                               "colour_space", "colour_bins"}));
    const auto fields = params.Fields();
    EXPECT_EQ(fields[0].second, "0.02");
    EXPECT_EQ(fields[1].second, "nearest-to-centroid");
    EXPECT_EQ(fields[7].second, "false");
    EXPECT_EQ(fields[8].second, "20000");
    EXPECT_EQ(fields[10].second, "hsv");
    EXPECT_EQ(fields[11].second, "8x3x3");
}

TEST(FeatureParamsText, SetReadsBackEveryField) {
    FeatureParams changed;
    changed.voxel_size = 0.013f;
    changed.keypoint_mode = KeypointMode::kNearestToCentre;
    changed.normal_radius = 0.031f;
    changed.image_width = 5;
    changed.support_length = 0.07f;
    changed.support_angle_cos = 0.25f;
    changed.min_points = 4;
    changed.esf = true;
    changed.esf_samples = 5000;
    changed.esf_seed = 18446744073709551615ull;
    changed.colour = {ColourSpace::kLab, {4, 5, 6}};
    FeatureParams read;
    for (const auto& [name, value] : changed.Fields()) EXPECT_TRUE(read.Set(name, value)) << name;
    EXPECT_EQ(read.Fields(), changed.Fields());
    EXPECT_EQ(read.Key(), changed.Key());
    EXPECT_EQ(read.esf_seed, changed.esf_seed);
    EXPECT_EQ(read.colour, changed.colour);
}

TEST(FeatureParamsText, SetRejectsBadValuesAndLeavesUnknownNames) {
    FeatureParams params;
    EXPECT_FALSE(params.Set("threads", "2"));
    EXPECT_FALSE(params.Set("k", "3"));
    const std::string before = params.Key();
    for (const auto& [name, value] :
         std::vector<std::pair<std::string, std::string>>{{"voxel_size", "abc"},
                                                          {"keypoint_mode", "centre"},
                                                          {"image_width", "8.5"},
                                                          {"esf", "1"},
                                                          {"esf_samples", ""},
                                                          {"esf_seed", "-1"},
                                                          {"colour_space", "yuv"},
                                                          {"colour_bins", "8x3"}}) {
        try {
            params.Set(name, value);
            ADD_FAILURE() << name << " = " << value << " was accepted";
        } catch (const InvalidArgument& error) {
            EXPECT_NE(std::string(error.what()).find("feature parameter " + name),
                      std::string::npos)
                << error.what();
        }
    }
    EXPECT_EQ(params.Key(), before);
}

TEST(FeatureParamsText, KeyOfTheDefaultsIsUnchangedAndEsfAndColourChangeIt) {
    FeatureParams params;
    const std::string base =
        "vs=0.0199999996;kp=centroid;nr=0.0500000007;iw=8;sl=0.0900000036;"
        "sac=0;min=10";
    EXPECT_EQ(params.Key(), base);
    params.esf_samples = 5000;  // read only when esf is on
    params.esf_seed = 7;
    EXPECT_EQ(params.Key(), base);
    params.esf = true;
    EXPECT_EQ(params.Key(), base + ";esf=5000,7");
    params.esf = false;
    params.colour.space = ColourSpace::kLab;
    params.colour.bins = {4, 4, 4};
    EXPECT_EQ(params.Key(), base + ";colour=lab4x4x4");
    std::set<std::string> keys;
    for (const bool esf : {false, true}) {
        for (const int samples : {5000, 20000}) {
            for (const ColourSpace space : {ColourSpace::kHsv, ColourSpace::kRgb}) {
                FeatureParams p;
                p.esf = esf;
                p.esf_samples = samples;
                p.colour.space = space;
                keys.insert(p.Key());
            }
        }
    }
    EXPECT_EQ(keys.size(), 6u);  // esf off: samples do not count
}

TEST(FeatureParamsText, ValidateChecksEsfAndColour) {
    FeatureParams params;
    params.esf_samples = 0;
    EXPECT_THROW(params.Validate(), InvalidArgument);
    params.esf_samples = 20000;
    params.colour.bins = {8, 0, 3};
    EXPECT_THROW(params.Validate(), InvalidArgument);
}

io::PointCloud Sphere() {
    io::PointCloud cloud;
    cloud.points = testing::RandomSphere(1500, 0.07f, {0.05f, -0.02f, 0.8f}, 3);
    cloud.width = static_cast<int>(cloud.points.size());
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
        cloud.colours.push_back({std::uint8_t(i % 256), 40, 200});
    }
    return cloud;
}

TEST(ExtractFeaturesEsf, EsfOnlyWhenOnAndEqualToEsf) {
    const io::PointCloud cloud = Sphere();
    FeatureParams params;
    EXPECT_EQ(ExtractFeatures(cloud, params).esf.size(), 0);
    params.esf = true;
    params.esf_samples = 3000;
    params.esf_seed = 5;
    const ViewFeatures features = ExtractFeatures(cloud, params);
    const Vector direct = Esf(cloud, EsfParams{3000, 64, 5});
    ASSERT_EQ(features.esf.size(), kEsfBins);
    EXPECT_EQ(std::memcmp(features.esf.data(), direct.data(), sizeof(float) * kEsfBins), 0);
    // Thread count does not change it.
    params.threads = 2;
    const ViewFeatures two = ExtractFeatures(cloud, params);
    EXPECT_EQ(std::memcmp(two.esf.data(), direct.data(), sizeof(float) * kEsfBins), 0);
}

TEST(ExtractFeaturesEsf, ColourHistogramFollowsTheParams) {
    const io::PointCloud cloud = Sphere();
    FeatureParams params;
    EXPECT_EQ(ExtractFeatures(cloud, params).colour.size(), kColourBins);
    params.colour = {ColourSpace::kRgb, {4, 4, 4}};
    const Vector colour = ExtractFeatures(cloud, params).colour;
    ASSERT_EQ(colour.size(), 64);
    EXPECT_TRUE(colour.isApprox(ColourHistogram(cloud, params.colour)));
}

TEST(ExtractFeaturesEsf, CollinearViewIsInvalidInputWithEsfOnly) {
    io::PointCloud cloud;
    for (int i = 0; i < 200; ++i) cloud.points.emplace_back(0.001f * float(i), 0.0f, 0.8f);
    cloud.width = 200;
    FeatureParams params;
    EXPECT_NO_THROW(ExtractFeatures(cloud, params));
    params.esf = true;
    EXPECT_THROW(ExtractFeatures(cloud, params), InvalidInput);
}

}  // namespace
}  // namespace oe3d::features
