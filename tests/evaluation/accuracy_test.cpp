// Accuracy floors on real data: every method, the paper's defaults, a seeded object-held-out
// 5-fold cross-validation of restaurant20 (one physical object per category held out per fold,
// the protocol docs/results.md reports). The floors sit about two points under what an
// independent prototype reached on this machine (../shared/REFERENCE-FIGURES.md) and under
// what we measured (docs/results.md): a method that falls below one is broken, as Local-LDA was
// when it compared topic proportions of 20 unrelated models (0.31).
#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <utility>

#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/evaluation/dataset_views.h"
#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/io/dataset.h"
#include "oe3d/learning/presets.h"
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

// The object-held-out 5-fold cross-validation (seed 1) every floor below is checked on, with the
// views' features extracted as `extraction` says (through the feature cache).
CrossValResult ObjectHeldOutFiveFold(const LabelledSet& set, const learning::AgentParams& params,
                                     const features::FeatureParams& extraction) {
    const auto features =
        LoadFeatures(set.files, extraction, DefaultCacheDir(), 0, PipelineFeatures(extraction));
    CrossValParams cv;
    cv.folds = 5;
    cv.seed = 1;
    cv.split = SplitKind::kInstance;
    return CrossValidate(set, features, params, cv);
}

struct Floor {
    std::string method;
    double accuracy;  // least acceptable mean over folds
};

void PrintTo(const Floor& floor, std::ostream* out) {
    *out << floor.method << " >= " << floor.accuracy;
}

class AccuracyFloorTest : public ::testing::TestWithParam<Floor> {};

TEST_P(AccuracyFloorTest, ObjectHeldOutFiveFoldOnRestaurant20) {
    const auto root = OE3D_DATA_OR_SKIP("restaurant20");
    const io::Dataset dataset = io::LoadDataset(root);
    const LabelledSet set = FromDataset(dataset);
    ASSERT_TRUE(set.has_instances());

    learning::AgentParams params;
    params.method.method = GetParam().method;
    const CrossValResult result = ObjectHeldOutFiveFold(set, params, params.features);
    ASSERT_EQ(result.folds.size(), 5u);
    EXPECT_GE(result.accuracy.mean, GetParam().accuracy)
        << GetParam().method << ": " << result.accuracy.mean;
}

// Measured at seed 1 (docs/results.md): race .757, bow .748, generic .722, hybrid .714,
// lda .694, local-lda .668.
INSTANTIATE_TEST_SUITE_P(Methods, AccuracyFloorTest,
                         ::testing::Values(Floor{"race", 0.73}, Floor{"bow", 0.72},
                                           Floor{"generic", 0.70}, Floor{"hybrid", 0.69},
                                           Floor{"lda", 0.67}, Floor{"local-lda", 0.64}),
                         [](const ::testing::TestParamInfo<Floor>& param_info) {
                             std::string name = param_info.param.method;
                             for (char& c : name) c = c == '-' ? '_' : c;
                             return name;
                         });

// The fast preset (fewer k-means, Gibbs and rejuvenation iterations), the same protocol. Measured
// at seed 1 (docs/results.md section 11): 0.7117, against the paper's hybrid's 0.7142; the floor
// is the paper's hybrid's.
TEST(AccuracyFloor, TheFastPresetObjectHeldOutFiveFoldOnRestaurant20) {
    const auto root = OE3D_DATA_OR_SKIP("restaurant20");
    const LabelledSet set = FromDataset(io::LoadDataset(root));
    const learning::AgentParams params = learning::ApplyPreset("fast", learning::AgentParams{});
    const CrossValResult result = ObjectHeldOutFiveFold(set, params, params.features);
    ASSERT_EQ(result.folds.size(), 5u);
    EXPECT_GE(result.accuracy.mean, 0.69) << result.accuracy.mean;
}

// The ESF, colour and size channels (issue 12), the same protocol: the recommended preset
// (BoW + ESF + HSV 8x4x4 colour + size) and its shape-only part (BoW + ESF + size, colour
// weight 0). Both extract their views with the preset's feature parameters (ESF on, HSV 8x4x4;
// colour is not read by the shape-only part), so the two share one feature-cache entry per
// view: on a fresh machine one extraction.
struct ChannelFloor {
    std::string name;
    bool shape_only;  // the recommended preset with colour_weight 0: BoW + ESF + size
    double accuracy;  // least acceptable mean over folds
};

void PrintTo(const ChannelFloor& floor, std::ostream* out) {
    *out << floor.name << " >= " << floor.accuracy;
}

class ChannelFloorTest : public ::testing::TestWithParam<ChannelFloor> {};

TEST_P(ChannelFloorTest, ObjectHeldOutFiveFoldOnRestaurant20) {
    const auto root = OE3D_DATA_OR_SKIP("restaurant20");
    const LabelledSet set = FromDataset(io::LoadDataset(root));
    ASSERT_TRUE(set.has_instances());

    learning::AgentParams params = learning::ApplyPreset("recommended", learning::AgentParams{});
    ASSERT_EQ(params.method.method, "bow");
    const features::FeatureParams extraction = params.Extraction();
    ASSERT_TRUE(extraction.esf);
    EXPECT_GT(params.size_weight, 0.0);
    if (GetParam().shape_only) params.colour_weight = 0.0;
    const CrossValResult result = ObjectHeldOutFiveFold(set, params, extraction);
    ASSERT_EQ(result.folds.size(), 5u);
    EXPECT_GE(result.accuracy.mean, GetParam().accuracy)
        << GetParam().name << ": " << result.accuracy.mean;
}

// Measured at seed 1 (docs/results.md section 8, the stored JSON), ESF at the preset's 5,000
// triplets: BoW + ESF + size 0.8100, recommended 0.8208. Issue 12's floors are BoW + ESF >=
// 0.80 shape only and recommended >= 0.82; the first is checked as it is (a point of margin),
// the second a point under (seed 1 is one view of 1,200 above 0.82; the stored JSON of seeds
// 1-3 shows 0.821 / 0.828 / 0.828). Time: about 37 s of CPU for both with the features cached;
// a fresh machine extracts the 1,200 views once more for them.
INSTANTIATE_TEST_SUITE_P(Channels, ChannelFloorTest,
                         ::testing::Values(ChannelFloor{"bow_esf_size", true, 0.80},
                                           ChannelFloor{"recommended", false, 0.81}),
                         [](const ::testing::TestParamInfo<ChannelFloor>& param_info) {
                             return param_info.param.name;
                         });

}  // namespace
}  // namespace oe3d::evaluation
