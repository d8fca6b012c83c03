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
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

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
    const auto features = LoadFeatures(set.files, params.features, DefaultCacheDir(), 0,
                                       PipelineFeatures(params.features));
    CrossValParams cv;
    cv.folds = 5;
    cv.seed = 1;
    cv.split = SplitKind::kInstance;
    const CrossValResult result = CrossValidate(set, features, params, cv);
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

}  // namespace
}  // namespace oe3d::evaluation
