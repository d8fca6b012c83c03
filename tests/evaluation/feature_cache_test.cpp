#include "oe3d/evaluation/feature_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>

#include "oe3d/core/error.h"
#include "test_data.h"

namespace oe3d::evaluation {
namespace {

void WriteText(const std::filesystem::path& file, const std::string& text) {
    std::ofstream(file, std::ios::binary) << text;
}

// A stand-in for the pipeline: features made from the file's bytes and the voxel size, so
// that a stale cache entry would show as wrong numbers. Counts its calls.
struct FakePipeline {
    std::atomic<int> calls{0};
    features::FeatureParams params;
    features::ViewFeatures operator()(const std::filesystem::path& file) {
        ++calls;
        const auto bytes = ReadFileBytes(file);
        features::ViewFeatures f;
        f.keypoints = FeatureMatrix::Constant(2, 3, static_cast<float>(bytes.size()));
        f.spin_images = FeatureMatrix::Constant(2, params.Bins(), params.voxel_size);
        f.spin_images(0, 0) = static_cast<float>(bytes.empty() ? 0 : bytes[0]);
        f.colour = Vector::Constant(4, 0.25f);
        return f;
    }
};

class FeatureCacheTest : public ::testing::Test {
  protected:
    void SetUp() override {
        for (int i = 0; i < 6; ++i) {
            files.push_back(dir / ("view_" + std::to_string(i) + ".pcd"));
            WriteText(files.back(), "view " + std::to_string(i));
        }
    }
    std::vector<features::ViewFeatures> Load(FakePipeline& fake, CacheStats& stats) {
        return LoadFeatures(
            files, fake.params, dir / "cache", 2,
            [&](const std::filesystem::path& f) { return fake(f); }, &stats);
    }
    oe3d::testing::TempDir dir;
    std::vector<std::filesystem::path> files;
};

TEST_F(FeatureCacheTest, SecondLoadComesFromTheCacheUnchanged) {
    FakePipeline fake;
    CacheStats stats;
    const auto first = Load(fake, stats);
    EXPECT_EQ(stats.computed, 6);
    EXPECT_EQ(fake.calls, 6);
    const auto second = Load(fake, stats);
    EXPECT_EQ(stats.hits, 6);
    EXPECT_EQ(fake.calls, 6);
    for (std::size_t i = 0; i < files.size(); ++i) {
        EXPECT_EQ(first[i].spin_images, second[i].spin_images);
        EXPECT_EQ(first[i].keypoints, second[i].keypoints);
        EXPECT_EQ(first[i].colour, second[i].colour);
    }
    // Nothing was written beside the views: only the cache folder was added.
    int entries = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
        if (e.is_regular_file()) ++entries;
    }
    EXPECT_EQ(entries, 6);
}

TEST_F(FeatureCacheTest, ChangedFileContentIsRecomputed) {
    FakePipeline fake;
    CacheStats stats;
    Load(fake, stats);
    WriteText(files[2], "a different view 2 of another length");
    const auto again = Load(fake, stats);
    EXPECT_EQ(stats.hits, 5);
    EXPECT_EQ(stats.computed, 1);
    EXPECT_FLOAT_EQ(again[2].keypoints(0, 0), 36.0f);
    EXPECT_FLOAT_EQ(again[2].spin_images(0, 0), static_cast<float>('a'));
}

TEST_F(FeatureCacheTest, ChangedParamsAreRecomputed) {
    FakePipeline fake;
    CacheStats stats;
    Load(fake, stats);
    fake.params.voxel_size = 0.04f;
    const auto coarse = Load(fake, stats);
    EXPECT_EQ(stats.computed, 6);
    EXPECT_FLOAT_EQ(coarse[0].spin_images(1, 1), 0.04f);
    fake.params.image_width = 4;
    const auto narrow = Load(fake, stats);
    EXPECT_EQ(stats.computed, 6);
    EXPECT_EQ(narrow[0].spin_images.cols(), 5 * 9);
    // Back to the first params: still cached.
    fake.params = features::FeatureParams{};
    Load(fake, stats);
    EXPECT_EQ(stats.hits, 6);
}

TEST_F(FeatureCacheTest, CorruptOrTruncatedEntriesAreRecomputed) {
    FakePipeline fake;
    CacheStats stats;
    const auto first = Load(fake, stats);
    FeatureCache cache(dir / "cache", fake.params.Key());
    const auto entry0 = cache.EntryPath(ContentHash(ReadFileBytes(files[0])));
    const auto entry1 = cache.EntryPath(ContentHash(ReadFileBytes(files[1])));
    ASSERT_TRUE(std::filesystem::exists(entry0));
    std::filesystem::resize_file(entry0, std::filesystem::file_size(entry0) / 2);
    WriteText(entry1, "OE3F garbage");
    const auto again = Load(fake, stats);
    EXPECT_EQ(stats.corrupt, 2);
    EXPECT_EQ(stats.computed, 2);
    EXPECT_EQ(again[0].spin_images, first[0].spin_images);
    EXPECT_EQ(again[1].spin_images, first[1].spin_images);
    Load(fake, stats);
    EXPECT_EQ(stats.hits, 6);  // rewritten
}

TEST_F(FeatureCacheTest, ANewerVersionIsNotRead) {
    FakePipeline fake;
    FeatureCache cache(dir / "cache", fake.params.Key());
    const auto hash = ContentHash(ReadFileBytes(files[0]));
    cache.Store(hash, fake(files[0]));
    ASSERT_TRUE(cache.Load(hash).has_value());
    auto bytes = ReadFileBytes(cache.EntryPath(hash));
    bytes[4] = static_cast<std::uint8_t>(kFeatureCacheVersion + 1);  // the version after "OE3F"
    WriteFileAtomically(cache.EntryPath(hash), bytes);
    EXPECT_FALSE(cache.Load(hash).has_value());
}

TEST_F(FeatureCacheTest, MissingViewIsAnIoError) {
    FakePipeline fake;
    CacheStats stats;
    files.push_back(dir / "missing.pcd");
    EXPECT_THROW(Load(fake, stats), IoError);
}

TEST(ContentHash, DistinguishesAndRepeats) {
    const std::vector<std::uint8_t> a = {1, 2, 3}, b = {1, 2, 4};
    EXPECT_EQ(ContentHash(a), ContentHash(a));
    EXPECT_NE(ContentHash(a), ContentHash(b));
    EXPECT_EQ(ContentHash(a).size(), 32u);
}

}  // namespace
}  // namespace oe3d::evaluation
