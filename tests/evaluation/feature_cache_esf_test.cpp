// The feature cache keeps ViewFeatures::esf (issue 12): a key with ESF on reads back the
// bins it stored, an entry without them is recomputed, and entries written before ESF (no
// bins after the colour histogram) still read under keys without ESF.
#include <gtest/gtest.h>

#include "oe3d/core/bytes.h"
#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/features/esf.h"
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

features::ViewFeatures Some(bool with_esf) {
    features::ViewFeatures f;
    f.keypoints = FeatureMatrix::Constant(2, 3, 0.5f);
    f.spin_images = FeatureMatrix::Constant(2, 153, 0.25f);
    f.colour = Vector::Constant(72, 1.0f / 72);
    if (with_esf) {
        f.esf = Vector::LinSpaced(features::kEsfBins, 0.0f, 1.0f);
        f.esf /= f.esf.sum();
    }
    return f;
}

TEST(FeatureCacheEsf, StoresAndReadsTheBins) {
    const oe3d::testing::TempDir dir;
    features::FeatureParams params;
    params.esf = true;
    const FeatureCache cache(dir / "cache", params.Key());
    cache.Store("hash", Some(true));
    const auto read = cache.Load("hash");
    ASSERT_TRUE(read.has_value());
    EXPECT_EQ(read->esf, Some(true).esf);
    EXPECT_EQ(read->spin_images, Some(true).spin_images);
}

TEST(FeatureCacheEsf, AnEsfKeyWithoutBinsIsRecomputed) {
    const oe3d::testing::TempDir dir;
    features::FeatureParams params;
    params.esf = true;
    const FeatureCache cache(dir / "cache", params.Key());
    cache.Store("hash", Some(false));
    EXPECT_FALSE(cache.Load("hash").has_value());
}

TEST(FeatureCacheEsf, KeysWithoutEsfReadAsBefore) {
    const oe3d::testing::TempDir dir;
    const FeatureCache cache(dir / "cache", features::FeatureParams{}.Key());
    cache.Store("hash", Some(false));
    const auto read = cache.Load("hash");
    ASSERT_TRUE(read.has_value());
    EXPECT_EQ(read->esf.size(), 0);
    EXPECT_EQ(read->colour, Some(false).colour);
}

}  // namespace
}  // namespace oe3d::evaluation
