#include "oe3d/features/features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>

#include "oe3d/core/error.h"
#include "oe3d/features/normals.h"
#include "oe3d/features/spin_image.h"
#include "oe3d/io/cloud_file.h"
#include "test_clouds.h"
#include "test_data.h"

namespace oe3d::features {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

io::PointCloud SphereCloud(std::size_t n, std::uint64_t seed) {
    io::PointCloud cloud;
    cloud.points = testing::RandomSphere(n, 0.07f, {0.05f, -0.02f, 0.8f}, seed);
    cloud.width = static_cast<int>(n);
    return cloud;
}

TEST(FeatureParams, DefaultsAreThePapers) {
    const FeatureParams params;
    EXPECT_NO_THROW(params.Validate());
    EXPECT_EQ(params.Bins(), 153);
    EXPECT_EQ(params.Key(),
              "vs=0.0199999996;kp=centroid;nr=0.0500000007;iw=8;sl=0.0900000036;"
              "sac=0;min=10");
}

TEST(FeatureParams, KeyChangesWithEveryResultField) {
    const FeatureParams base;
    auto changed = [&](auto edit) {
        FeatureParams p = base;
        edit(p);
        return p.Key() != base.Key();
    };
    EXPECT_TRUE(changed([](FeatureParams& p) { p.voxel_size = 0.01f; }));
    EXPECT_TRUE(
        changed([](FeatureParams& p) { p.keypoint_mode = KeypointMode::kNearestToCentre; }));
    EXPECT_TRUE(changed([](FeatureParams& p) { p.normal_radius = 0.015f; }));
    EXPECT_TRUE(changed([](FeatureParams& p) { p.image_width = 4; }));
    EXPECT_TRUE(changed([](FeatureParams& p) { p.support_length = 0.05f; }));
    EXPECT_TRUE(changed([](FeatureParams& p) { p.support_angle_cos = 0.5f; }));
    EXPECT_FALSE(changed([](FeatureParams& p) { p.threads = 2; }));
}

TEST(FeatureParams, RejectsValuesThatCannotWork) {
    const auto rejects = [](auto edit, const std::string& name) {
        FeatureParams p;
        edit(p);
        try {
            p.Validate();
        } catch (const InvalidArgument& error) {
            EXPECT_NE(std::string(error.what()).find(name), std::string::npos) << error.what();
            return true;
        }
        return false;
    };
    for (const float bad : {0.0f, -0.02f, 10.5f, kNaN, std::numeric_limits<float>::infinity()}) {
        EXPECT_TRUE(rejects([&](FeatureParams& p) { p.voxel_size = bad; }, "voxel_size"));
        EXPECT_TRUE(rejects([&](FeatureParams& p) { p.normal_radius = bad; }, "normal_radius"));
        EXPECT_TRUE(rejects([&](FeatureParams& p) { p.support_length = bad; }, "support_length"));
    }
    for (const int bad : {0, -1, 65, 1000}) {
        EXPECT_TRUE(rejects([&](FeatureParams& p) { p.image_width = bad; }, "image_width"));
    }
    for (const float bad : {-0.1f, 1.5f, kNaN}) {
        EXPECT_TRUE(
            rejects([&](FeatureParams& p) { p.support_angle_cos = bad; }, "support_angle_cos"));
    }
    EXPECT_TRUE(rejects([](FeatureParams& p) { p.min_points = 0; }, "min_points"));
    EXPECT_TRUE(rejects([](FeatureParams& p) { p.threads = -1; }, "threads"));
    EXPECT_TRUE(rejects([](FeatureParams& p) { p.keypoint_mode = static_cast<KeypointMode>(7); },
                        "keypoint_mode"));
    EXPECT_FALSE(rejects([](FeatureParams& p) { p.image_width = 64; }, ""));
    EXPECT_FALSE(rejects([](FeatureParams& p) { p.support_angle_cos = 1.0f; }, ""));
}

TEST(ExtractFeatures, TooFewPointsIsInvalidInputSayingHowMany) {
    io::PointCloud cloud;
    cloud.points = {{0, 0, 0}, {0.01f, 0, 0}, {0, 0.01f, 0}};
    try {
        ExtractFeatures(cloud, FeatureParams{});
        FAIL() << "no exception";
    } catch (const InvalidInput& error) {
        EXPECT_NE(std::string(error.what()).find("3 points"), std::string::npos) << error.what();
    }
    FeatureParams bad;
    bad.voxel_size = -1.0f;
    EXPECT_THROW(ExtractFeatures(cloud, bad), InvalidArgument);
    EXPECT_THROW(ExtractFeatures(io::PointCloud{}, FeatureParams{}), InvalidInput);
}

// The fast path (normals only where read) must equal normals everywhere + SpinImages.
TEST(ExtractFeatures, EqualsTheFullPipelineWithEveryNormal) {
    const io::PointCloud cloud = SphereCloud(6000, 61);
    for (const float support_angle : {0.0f, 0.5f}) {
        FeatureParams params;
        params.support_angle_cos = support_angle;
        params.normal_radius = 0.02f;
        const ViewFeatures features = ExtractFeatures(cloud, params);

        const PointIndex index(cloud.points);
        const auto keypoints =
            VoxelKeypoints(cloud.points, index, params.voxel_size, params.keypoint_mode);
        std::vector<std::uint32_t> all(cloud.size());
        std::iota(all.begin(), all.end(), 0u);
        const auto normals =
            EstimateNormals(cloud.points, index, all, params.normal_radius, {0, 0, 0}, 1);
        const FeatureMatrix expected =
            SpinImages(cloud.points, normals, index, keypoints, {8, 0.09f, support_angle}, 1);
        ASSERT_EQ(features.spin_images.rows(), static_cast<Eigen::Index>(keypoints.size()));
        EXPECT_TRUE((features.spin_images.array() == expected.array()).all());
        for (std::size_t k = 0; k < keypoints.size(); ++k) {
            EXPECT_EQ(features.keypoints.row(static_cast<Eigen::Index>(k)).transpose(),
                      cloud.points[keypoints[k]]);
        }
        EXPECT_EQ(features.colour.size(), 0);
    }
}

// The radius (the size channel): the farthest point from the centroid, exact on a known cloud,
// unmoved by a translation and scaled with the cloud; ExtractFeatures measures it.
TEST(ViewRadius, IsTheFarthestPointFromTheCentroid) {
    // A cross of 2 + 4 points: centroid at (0.1, 0, 0) + (1, 2, 3) offset, farthest at 0.3 m.
    std::vector<Eigen::Vector3f> points = {{-0.2f, 0, 0},    {0.4f, 0, 0},    {0.1f, 0.1f, 0},
                                           {0.1f, -0.1f, 0}, {0.1f, 0, 0.1f}, {0.1f, 0, -0.1f}};
    for (auto& p : points) p += Eigen::Vector3f(1, 2, 3);
    EXPECT_NEAR(ViewRadius(points), 0.3f, 1e-6f);
    for (auto& p : points) p *= 2.0f;
    EXPECT_NEAR(ViewRadius(points), 0.6f, 2e-6f);
    EXPECT_EQ(ViewRadius({}), 0.0f);
    const io::PointCloud cloud = SphereCloud(6000, 61);
    const ViewFeatures features = ExtractFeatures(cloud, FeatureParams{});
    EXPECT_EQ(features.radius, ViewRadius(cloud.points));
    EXPECT_GT(features.radius, 0.0f);
}

TEST(ExtractFeatures, IndependentOfThreadCountOnARealView) {
    const auto path = OE3D_DATA_OR_SKIP("fixtures/objects/good_bottle.pcd");
    const io::PointCloud cloud = io::LoadCloud(path);
    FeatureParams params;
    params.support_angle_cos = 0.3f;  // the path that needs the support points' normals too
    const ViewFeatures one = ExtractFeatures(cloud, params);
    for (const int threads : {2, 3, 0}) {
        params.threads = threads;
        const ViewFeatures other = ExtractFeatures(cloud, params);
        EXPECT_TRUE((one.spin_images.array() == other.spin_images.array()).all()) << threads;
        EXPECT_TRUE((one.keypoints.array() == other.keypoints.array()).all()) << threads;
    }
}

// Golden numbers on the real fixture views at the paper's defaults (pinned from this
// implementation after it matched PCL 1.13 in pcl/pcl_oracle_test.cpp).
struct Golden {
    const char* file;
    Eigen::Index keypoints;
    Eigen::Index row;
    int bin;
    float value;
};

class GoldenViews : public ::testing::TestWithParam<Golden> {};

TEST_P(GoldenViews, KeypointCountAndPinnedBins) {
    const Golden golden = GetParam();
    const auto path = OE3D_DATA_OR_SKIP(std::string("fixtures/objects/") + golden.file);
    const io::PointCloud cloud = io::LoadCloud(path);
    const ViewFeatures features = ExtractFeatures(cloud, FeatureParams{});
    ASSERT_EQ(features.keypoints.rows(), golden.keypoints);
    ASSERT_EQ(features.spin_images.cols(), 153);
    EXPECT_NEAR(features.spin_images(golden.row, golden.bin), golden.value, 1e-6f);
    for (Eigen::Index r = 0; r < features.spin_images.rows(); ++r) {
        const float sum = features.spin_images.row(r).sum();
        EXPECT_TRUE(std::abs(sum - 1.0f) < 1e-5f || sum == 0.0f) << "row " << r;
    }
    if (cloud.has_colour()) {
        ASSERT_EQ(features.colour.size(), 72);
        EXPECT_NEAR(features.colour.sum(), 1.0f, 1e-5f);
    }
}

const Golden kGolden[] = {
    {"milk.pcd", 206, 103, 127, 0.113100812f},
    {"milk_color.pcd", 206, 103, 127, 0.113100812f},
    {"good_bottle.pcd", 105, 52, 93, 0.0893997476f},
    {"good_bowl.pcd", 110, 55, 128, 0.10300108f},
    {"good_plate.pcd", 125, 62, 76, 0.126853317f},
    {"good_vase.pcd", 85, 42, 75, 0.0893860385f},
    {"wrgbd_apple_1_1_1.pcd", 43, 21, 92, 0.100344993f},
    {"wrgbd_banana_1_1_1.pcd", 44, 22, 59, 0.108188562f},
};

std::string GoldenName(const ::testing::TestParamInfo<Golden>& param_info) {
    const std::string file = param_info.param.file;
    return file.substr(0, file.find('.'));
}

INSTANTIATE_TEST_SUITE_P(Fixtures, GoldenViews, ::testing::ValuesIn(kGolden), GoldenName);

}  // namespace
}  // namespace oe3d::features
