#include "oe3d/evaluation/feature_source.h"

#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <fstream>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/evaluation/dataset_views.h"
#include "oe3d/evaluation/splits.h"
#include "oe3d/io/dataset.h"
#include "oe3d/representation/method.h"
#include "synthetic_set.h"
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

void WriteText(const std::filesystem::path& file, const std::string& text) {
    std::ofstream(file, std::ios::binary) << text;
}

// A stand-in for the pipeline: `keypoints` spin images made from the file's bytes, so that the
// features of two views differ and a stale entry would show as wrong numbers. Counts its calls.
struct FakePipeline {
    int keypoints = 3;
    std::atomic<int> calls{0};
    features::ViewFeatures operator()(const std::filesystem::path& file) {
        ++calls;
        const auto bytes = ReadFileBytes(file);
        features::ViewFeatures f;
        f.keypoints = FeatureMatrix::Constant(keypoints, 3, static_cast<float>(bytes.size()));
        f.spin_images = FeatureMatrix::Constant(keypoints, features::FeatureParams{}.Bins(), 0.5f);
        for (int k = 0; k < keypoints; ++k) {
            f.spin_images(k, 0) =
                static_cast<float>(bytes[static_cast<std::size_t>(k) % bytes.size()]);
        }
        f.colour = Vector::Constant(4, 0.25f);
        f.radius = 0.1f;
        return f;
    }
    ComputeFeatures Compute() {
        return [this](const std::filesystem::path& file) { return (*this)(file); };
    }
};

bool SameFeatures(const features::ViewFeatures& a, const features::ViewFeatures& b) {
    return a.keypoints == b.keypoints && a.spin_images == b.spin_images && a.colour == b.colour &&
           a.esf == b.esf && a.radius == b.radius;
}

class CachedFeatureSourceTest : public ::testing::Test {
  protected:
    void MakeViews(int count) {
        for (int i = 0; i < count; ++i) {
            files.push_back(dir / ("view_" + std::to_string(i) + ".pcd"));
            WriteText(files.back(), "view " + std::to_string(i) + std::string(i % 5, 'x'));
        }
    }
    std::filesystem::path Entry(std::size_t view) const {
        return FeatureCache(cache, params.Key()).EntryPath(ViewContentHash(files[view]));
    }
    oe3d::testing::TempDir dir;
    std::filesystem::path cache = dir / "cache";
    features::FeatureParams params;
    std::vector<std::filesystem::path> files;
};

TEST_F(CachedFeatureSourceTest, GivesEveryViewTheFeaturesTheVectorPathLoads) {
    MakeViews(8);
    FakePipeline fake;
    CacheStats computed_stats;
    const CachedFeatureSource first(files, params, cache, 2, fake.Compute(), &computed_stats);
    EXPECT_EQ(computed_stats.computed, 8);
    EXPECT_EQ(fake.calls, 8);
    CacheStats stats;
    const auto held = LoadFeatures(files, params, cache, 2, fake.Compute(), &stats);
    EXPECT_EQ(stats.hits, 8);
    CacheStats again_stats;
    const CachedFeatureSource again(files, params, cache, 2, fake.Compute(), &again_stats);
    EXPECT_EQ(again_stats.hits, 8);
    EXPECT_EQ(again_stats.computed, 0);
    EXPECT_EQ(fake.calls, 8);
    ASSERT_EQ(again.size(), 8u);
    for (std::size_t v = 0; v < files.size(); ++v) {
        EXPECT_TRUE(SameFeatures(first.Get(v), held[v])) << v;
        EXPECT_TRUE(SameFeatures(again.Get(v), held[v])) << v;
        EXPECT_EQ(again.SpinImageRows(v), static_cast<std::size_t>(held[v].spin_images.rows()));
    }
    EXPECT_EQ(fake.calls, 8);  // Get read the entries, computed nothing
    EXPECT_EQ(again.recomputed(), 0);
}

// The point of the source: a set's features are not in memory. The heap grows by the source's
// bookkeeping (a file name, a hash and a count a view), not by the features of its views, which
// holding them (LoadFeatures) costs.
TEST_F(CachedFeatureSourceTest, HoldsNoViewsFeatures) {
    MakeViews(200);
    FakePipeline fake;
    fake.keypoints = 200;  // 200 x 153 floats: 122 KB of spin images a view, 24 MB in all
    const std::size_t view_bytes = 200 * (153 + 3) * sizeof(float);
    // One thread, so that every allocation is in the arena mallinfo2 reports.
    { const CachedFeatureSource fill(files, params, cache, 1, fake.Compute()); }
    const auto before = mallinfo2().uordblks;
    const CachedFeatureSource source(files, params, cache, 1, fake.Compute());
    const auto with_source = mallinfo2().uordblks;
    EXPECT_LT(with_source - before, files.size() * 512)
        << "bytes a view: " << (with_source - before) / files.size();
    const auto held = LoadFeatures(files, params, cache, 1, fake.Compute());
    const auto with_held = mallinfo2().uordblks;
    EXPECT_GT(with_held - with_source, files.size() * view_bytes);  // what the source saves
    EXPECT_TRUE(SameFeatures(source.Get(123), held[123]));
}

TEST_F(CachedFeatureSourceTest, AnEntryGoneSinceIsRecomputedFromTheSameView) {
    MakeViews(4);
    FakePipeline fake;
    const CachedFeatureSource source(files, params, cache, 1, fake.Compute());
    const auto before = source.Get(2);
    ASSERT_TRUE(std::filesystem::remove(Entry(2)));
    EXPECT_TRUE(SameFeatures(source.Get(2), before));
    EXPECT_EQ(source.recomputed(), 1);
    EXPECT_TRUE(std::filesystem::exists(Entry(2)));  // stored again
    WriteText(Entry(3), "OE3F spoilt");
    EXPECT_TRUE(SameFeatures(source.Get(3), fake(files[3])));
    EXPECT_EQ(source.recomputed(), 2);
}

TEST_F(CachedFeatureSourceTest, AViewChangedSinceItsEntryWentIsAnErrorNamingIt) {
    MakeViews(3);
    FakePipeline fake;
    const CachedFeatureSource source(files, params, cache, 1, fake.Compute());
    ASSERT_TRUE(std::filesystem::remove(Entry(1)));
    WriteText(files[1], "another view now");
    try {
        source.Get(1);
        FAIL() << "no error";
    } catch (const IoError& error) {
        EXPECT_NE(std::string(error.what()).find(files[1].string() + ": changed"),
                  std::string::npos)
            << error.what();
    }
    EXPECT_EQ(source.recomputed(), 0);
}

TEST_F(CachedFeatureSourceTest, ErrorsOfTheViewsAndTheParameters) {
    MakeViews(3);
    FakePipeline fake;
    EXPECT_THROW(CachedFeatureSource(files, params, "", 1, fake.Compute()), InvalidArgument);
    features::FeatureParams bad = params;
    bad.voxel_size = -1.0f;
    EXPECT_THROW(CachedFeatureSource(files, bad, cache, 1, fake.Compute()), InvalidArgument);
    // A view the pipeline refuses fails the source with the pipeline's error.
    const auto refuse = [&](const std::filesystem::path& file) -> features::ViewFeatures {
        if (file == files[1]) throw InvalidInput(file.string() + ": 4 points, need at least 10");
        return fake(file);
    };
    try {
        CachedFeatureSource source(files, params, cache, 1, refuse);
        FAIL() << "no error";
    } catch (const InvalidInput& error) {
        EXPECT_NE(std::string(error.what()).find("view_1.pcd: 4 points"), std::string::npos);
    }
    // A view that is not there.
    files.push_back(dir / "missing.pcd");
    EXPECT_THROW(CachedFeatureSource(files, params, cache, 1, fake.Compute()), IoError);
}

// On real views: the source reads back what LoadFeatures holds, and the default pool cap is far
// above every pool restaurant20 makes (any pool is a subset of its views), so that every result
// on it is the uncapped one.
TEST(CachedFeatureSource, OnRestaurant20TheVectorPathsFeaturesAndAPoolCapThatDoesNotBind) {
    const auto root = OE3D_DATA_OR_SKIP("restaurant20");
    const LabelledSet set = FromDataset(io::LoadDataset(root));
    const features::FeatureParams params;
    const auto held =
        LoadFeatures(set.files, params, DefaultCacheDir(), 0, PipelineFeatures(params));
    const CachedFeatureSource source(set.files, params, DefaultCacheDir(), 0,
                                     PipelineFeatures(params));
    ASSERT_EQ(source.size(), held.size());
    std::int64_t rows = 0;
    for (std::size_t v = 0; v < held.size(); ++v) {
        ASSERT_TRUE(SameFeatures(source.Get(v), held[v])) << set.files[v];
        rows += static_cast<std::int64_t>(source.SpinImageRows(v));
    }
    EXPECT_GT(rows, 50000);
    EXPECT_LT(rows, kDefaultPoolMaxRows / 8) << "restaurant20 has " << rows << " spin images";
}

TEST(StackSpinImages, StacksAsTheRepresentationsPoolDoes) {
    auto data = testing::MakeSyntheticSet(3, 2, 4, 5);
    data.features[3].spin_images.resize(0, data.features[3].spin_images.cols());  // no keypoints
    data.features[3].keypoints.resize(0, 3);
    const MemoryFeatureSource source(data.features);
    const std::vector<std::size_t> some = {0, 3, 7, 8, 20};
    EXPECT_EQ(StackSpinImages(source, some), representation::StackPool(data.features, some));
    std::vector<std::size_t> all(data.features.size());
    for (std::size_t v = 0; v < all.size(); ++v) all[v] = v;
    EXPECT_EQ(StackSpinImages(source, all), representation::StackPool(data.features));
    EXPECT_EQ(StackSpinImages(source, {}).rows(), 0);
    data.features[8].spin_images = FeatureMatrix::Constant(2, 7, 0.1f);
    EXPECT_THROW(StackSpinImages(MemoryFeatureSource(data.features), some), InvalidInput);
}

}  // namespace
}  // namespace oe3d::evaluation
