#include "pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <span>

#include "cloud_decoding.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/memory/memory.h"
#include "oe3d/representation/method.h"
#include "oe3d/scene/recognition.h"
#include "oe3d/scene/segmentation.h"
#include "test_data.h"

namespace oe3d::ros_node {
namespace {

constexpr std::uint64_t kSecond = 1000000000ull;

// A race memory taught learn33's objects as experiments/scene_demo.sh teaches them (a bowl's
// inside and outside, four mug segments: two categories with a spread of their own).
std::filesystem::path MakeMemory(const testing::TempDir& dir,
                                 const std::filesystem::path& learn33) {
    const auto path = dir / "scene.oe3d";
    learning::AgentParams params;
    params.method.method = "race";
    const auto segmentation = scene::SegmentTableTop(io::LoadCloud(learn33), {});
    const auto views = scene::ObjectFeatures(segmentation, params.Extraction(), 2);
    auto memory = memory::Memory::Create(path, params, representation::StackPool(views));
    const auto labels = scene::ResolveLabels(
        "0=cookie-tin,1=pot,2=bowl,130x270=bowl,3=mug,7=mug,4=mug,6=mug", segmentation);
    for (const auto& [object, category] : labels) {
        memory.Teach(category, std::span(&views[static_cast<std::size_t>(object)], 1));
    }
    return path;
}

Settings SettingsFor(const std::filesystem::path& memory) {
    Settings settings;
    settings.Set("memory", memory.string());
    settings.Set("history", 2);
    return settings;
}

SceneResult ProcessFile(Pipeline& pipeline, const std::filesystem::path& scene,
                        std::uint64_t stamp) {
    const EncodedCloud encoded = EncodeCloudFile(scene);
    return pipeline.Process(encoded.layout, encoded.data.data(), encoded.data.size(), stamp,
                            "camera");
}

struct Fixture {
    std::filesystem::path learn33, learn36, learn38;
};

// The node's answers for a cloud equal `oe3d scene recognize`'s way for its file: the file's
// segmentation, ObjectFeatures on one thread, the memory's Recognize, the unknown rule.
TEST(Pipeline, AnswersAsSceneRecognizeDoes) {
    const auto learn33 = OE3D_DATA_OR_SKIP("mosd_learn/learn33.pcd");
    const auto learn36 = OE3D_DATA_OR_SKIP("mosd_learn/learn36.pcd");
    testing::TempDir dir;
    const auto path = MakeMemory(dir, learn33);
    for (double threshold : {0.0, 0.001}) {
        Settings settings = SettingsFor(path);
        settings.Set("unknown_threshold", threshold);
        Pipeline pipeline(settings);
        const SceneResult result = ProcessFile(pipeline, learn36, 5 * kSecond);
        ASSERT_EQ(result.problem, CloudProblem::kNone) << result.reason;

        auto memory = memory::Memory::Open(path, memory::Mode::kRead);
        const io::PointCloud cloud = io::LoadCloud(learn36);
        const auto segmentation = scene::SegmentTableTop(cloud, {});
        const auto views = scene::ObjectFeatures(segmentation, memory.params().Extraction(), 1);
        const scene::UnknownRule rule(memory.agent(), threshold);
        ASSERT_EQ(result.objects.size(), segmentation.objects.size());
        int unknown = 0;
        for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
            learning::Recognition expected;
            if (views[o].keypoints.rows() > 0) expected = rule.Apply(memory.Recognize(views[o]));
            const ObjectResult& got = result.objects[o];
            const auto& object = segmentation.objects[o];
            EXPECT_EQ(got.category, expected.category) << o;
            EXPECT_EQ(got.distance, expected.distance) << o;
            EXPECT_EQ(got.normalised_distance, rule.Normalised(expected)) << o;
            EXPECT_EQ(got.points, static_cast<int>(object.indices.size()));
            EXPECT_EQ(got.centroid[0], object.centroid.x());
            EXPECT_EQ(got.max[2], object.max.z());
            ASSERT_TRUE(object.box);
            EXPECT_EQ(got.box[0], object.box->col_min);
            EXPECT_EQ(got.box[3], object.box->row_max);
            ASSERT_EQ(got.indices.size(), object.indices.size());
            EXPECT_EQ(got.indices.front(),
                      static_cast<std::uint32_t>(
                          cloud.pixel[static_cast<std::size_t>(object.indices.front())]));
            unknown += got.unknown;
        }
        if (threshold > 0.0) {
            EXPECT_GT(unknown, 0) << "the threshold rejects nothing";
        }
    }
}

TEST(Pipeline, TeachesByIndexAndPixelAndSeesOtherProcessesChanges) {
    const auto learn33 = OE3D_DATA_OR_SKIP("mosd_learn/learn33.pcd");
    const auto learn36 = OE3D_DATA_OR_SKIP("mosd_learn/learn36.pcd");
    const auto learn38 = OE3D_DATA_OR_SKIP("mosd_learn/learn38.pcd");
    testing::TempDir dir;
    const auto path = MakeMemory(dir, learn33);
    Pipeline pipeline(SettingsFor(path));
    EXPECT_THROW(pipeline.Label({0, 0, 0, 0, "x", false}), InvalidInput);  // nothing segmented

    const SceneResult first = ProcessFile(pipeline, learn36, 7 * kSecond);
    ASSERT_GE(first.objects.size(), 2u);
    const LabelResult taught = pipeline.Label({7 * kSecond, 1, 0, 0, "basin", false});
    EXPECT_EQ(taught.index, 1);
    EXPECT_TRUE(taught.created);
    EXPECT_EQ(taught.instances, 1);
    // By pixel: the centre of object 0's image box names object 0 (its box is the smallest one
    // containing it, or object 0 is the only one).
    const auto& box = first.objects[0].box;
    const int col = (box[0] + box[2]) / 2, row = (box[1] + box[3]) / 2;
    const auto expected =
        scene::ResolveLabels(std::to_string(col) + "x" + std::to_string(row) + "=a",
                             scene::SegmentTableTop(io::LoadCloud(learn36), {}));
    const LabelResult by_pixel = pipeline.Label({0, -1, col, row, "basin", true});
    EXPECT_EQ(by_pixel.index, expected.begin()->first);
    EXPECT_EQ(by_pixel.stamp_ns, 7 * kSecond);
    EXPECT_FALSE(by_pixel.created);
    EXPECT_EQ(by_pixel.instances, 2);

    std::int64_t generation = 0;
    auto categories = pipeline.Categories(&generation);
    ASSERT_EQ(categories.size(), 5u);
    EXPECT_EQ(categories.back().name, "basin");
    EXPECT_EQ(categories.back().instances, 2);

    // Bad requests change nothing.
    EXPECT_THROW(pipeline.Label({7 * kSecond, 99, 0, 0, "x", false}), InvalidInput);
    EXPECT_THROW(pipeline.Label({8 * kSecond, 0, 0, 0, "x", false}), InvalidInput);
    EXPECT_THROW(pipeline.Label({7 * kSecond, 0, 0, 0, "unknown", false}), InvalidArgument);
    EXPECT_THROW(pipeline.Forget("no-such"), InvalidInput);
    std::int64_t after = 0;
    EXPECT_EQ(pipeline.Categories(&after).size(), 5u);
    EXPECT_EQ(after, generation);

    // The node's next cloud sees its own teach; another process's change too.
    const SceneResult second = ProcessFile(pipeline, learn36, 8 * kSecond);
    EXPECT_EQ(second.objects[1].category, "basin");
    EXPECT_LT(second.objects[1].distance, 1e-6);  // the taught view itself
    {
        auto other = memory::Memory::Open(path, memory::Mode::kWrite);
        other.Rename("basin", "sink");
    }
    const SceneResult third = ProcessFile(pipeline, learn36, 9 * kSecond);
    EXPECT_EQ(third.objects[1].category, "sink");

    // history 2: the cloud stamped 7 s is gone, 8 and 9 remain.
    EXPECT_THROW(pipeline.Label({7 * kSecond, 0, 0, 0, "x", false}), InvalidInput);
    std::uint64_t stamp = 8 * kSecond;
    std::string frame;
    const auto clouds = pipeline.ObjectClouds(&stamp, {1}, &frame);
    ASSERT_EQ(clouds.size(), 1u);
    EXPECT_EQ(clouds[0].xyz.size(), 3u * static_cast<std::size_t>(second.objects[1].points));
    EXPECT_EQ(frame, "camera");
    stamp = 0;
    EXPECT_EQ(pipeline.ObjectClouds(&stamp, {}, &frame).size(), third.objects.size());
    EXPECT_EQ(stamp, 9 * kSecond);

    pipeline.Rename("sink", "basin");
    pipeline.Forget("basin");
    EXPECT_EQ(pipeline.Categories(nullptr).size(), 4u);

    // A scene without the object: learn38 is answered with the four categories.
    const SceneResult fourth = ProcessFile(pipeline, learn38, 10 * kSecond);
    for (const auto& object : fourth.objects) EXPECT_NE(object.category, "basin");
}

TEST(Pipeline, BadCloudsAreReportedAndTheNextIsAnswered) {
    const auto learn33 = OE3D_DATA_OR_SKIP("mosd_learn/learn33.pcd");
    const auto learn36 = OE3D_DATA_OR_SKIP("mosd_learn/learn36.pcd");
    testing::TempDir dir;
    Pipeline pipeline(SettingsFor(MakeMemory(dir, learn33)));
    const EncodedCloud good = EncodeCloudFile(learn36);
    for (CloudProblem p :
         {CloudProblem::kEmpty, CloudProblem::kEncoding, CloudProblem::kFieldLayout,
          CloudProblem::kUnorganized, CloudProblem::kNoColour, CloudProblem::kNoFinitePoints}) {
        const EncodedCloud bad = MakeBadCloud(good, p);
        const SceneResult result =
            pipeline.Process(bad.layout, bad.data.data(), bad.data.size(), kSecond, "camera");
        EXPECT_EQ(result.problem, p);
        EXPECT_FALSE(result.reason.empty());
        EXPECT_TRUE(result.objects.empty());
    }
    // A view without a table: every point on a wall facing the camera (z = 1 m), whose normal
    // is 90 degrees from the camera's vertical.
    EncodedCloud wall = good;
    for (std::size_t i = 0; i + 32 <= wall.data.size(); i += 32) {
        float x;
        std::memcpy(&x, wall.data.data() + i, 4);
        if (!std::isfinite(x)) continue;
        const float z = 1.0f;
        std::memcpy(wall.data.data() + i + 8, &z, 4);
    }
    const SceneResult bumpy =
        pipeline.Process(wall.layout, wall.data.data(), wall.data.size(), kSecond, "camera");
    EXPECT_EQ(bumpy.problem, CloudProblem::kNoTable) << bumpy.reason;
    const SceneResult next =
        pipeline.Process(good.layout, good.data.data(), good.data.size(), 2 * kSecond, "camera");
    EXPECT_EQ(next.problem, CloudProblem::kNone);
    EXPECT_FALSE(next.objects.empty());
}

}  // namespace
}  // namespace oe3d::ros_node
