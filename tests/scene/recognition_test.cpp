#include "oe3d/scene/recognition.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/io/cloud_file.h"
#include "test_data.h"

namespace oe3d::scene {
namespace {

Segmentation BoxedObjects() {
    Segmentation segmentation;
    const ImageBox boxes[] = {{100, 100, 200, 220}, {150, 150, 180, 190}, {400, 50, 450, 90}};
    for (const auto& box : boxes) {
        SegmentedObject object;
        object.box = box;
        segmentation.objects.push_back(object);
    }
    return segmentation;
}

TEST(ResolveLabels, NamesObjectsByIndexOrImagePosition) {
    const auto segmentation = BoxedObjects();
    const auto labels = ResolveLabels("0=mug, 2=bowl", segmentation);
    EXPECT_EQ(labels, (std::map<int, std::string>{{0, "mug"}, {2, "bowl"}}));
    // Inside two boxes: the smaller one; outside every box: the nearest.
    EXPECT_EQ(ResolveLabels("160x160=cup", segmentation).at(1), "cup");
    EXPECT_EQ(ResolveLabels("120x110=cup", segmentation).at(0), "cup");
    EXPECT_EQ(ResolveLabels("500x60=can", segmentation).at(2), "can");
    EXPECT_EQ(ResolveLabels("0=mug,110x110=mug", segmentation).size(), 1u);
}

TEST(ResolveLabels, RejectsWhatCannotBeMeant) {
    const auto segmentation = BoxedObjects();
    for (const char* bad : {"", "mug", "3=mug", "-1=mug", "x=mug", "1=", "1=unknown", "12x=mug",
                            "0=mug,110x110=cup", "1.5=mug"}) {
        SCOPED_TRACE(bad);
        EXPECT_THROW(ResolveLabels(bad, segmentation), InvalidArgument);
    }
    Segmentation unorganized;
    unorganized.objects.resize(2);
    EXPECT_NO_THROW(ResolveLabels("1=mug", unorganized));
    EXPECT_THROW(ResolveLabels("10x10=mug", unorganized), InvalidArgument);
}

// restaurant20: 13 categories (bowls, mugs, cans) taught from objects 0-2; known test views
// from object 4 (never taught), unknown test views from the 7 categories never taught
// (cartons, cutlery, plate).
struct Split {
    std::vector<std::string> taught = {"bowl",   "classicBowl", "soupbowl",  "cup",    "mug",
                                       "fatmug", "highmug",     "flowermug", "mixmug", "cocacola",
                                       "pepsi",  "fanta",       "sprite"};
    std::vector<std::string> held_out = {"juice", "milk",  "yogurt", "fork",
                                         "knife", "spoon", "plate"};
};

features::ViewFeatures Features(const std::filesystem::path& root, const std::string& category,
                                int i) {
    const auto path = root / category / (category + "_" + std::to_string(i) + ".pcd");
    return features::ExtractFeatures(io::LoadCloud(path), learning::AgentParams{}.features);
}

TEST(UnknownRule, RejectsHeldOutCategoriesMoreOftenThanTaughtOnes) {
    const auto root = OE3D_DATA_OR_SKIP("restaurant20");
    const Split split;
    learning::AgentParams params;
    params.method.method = "bow";
    std::vector<std::vector<features::ViewFeatures>> taught;
    std::vector<FeatureMatrix> pool_parts;
    Eigen::Index rows = 0;
    for (const auto& category : split.taught) {
        taught.emplace_back();
        for (int i = 0; i < 15; ++i) {
            if (i % 5 > 2) continue;  // objects 0, 1, 2
            taught.back().push_back(Features(root, category, i));
            pool_parts.push_back(taught.back().back().spin_images);
            rows += pool_parts.back().rows();
        }
    }
    FeatureMatrix pool(rows, pool_parts.front().cols());
    Eigen::Index row = 0;
    for (const auto& part : pool_parts) {
        pool.middleRows(row, part.rows()) = part;
        row += part.rows();
    }
    learning::Agent agent(params, pool);
    for (std::size_t c = 0; c < taught.size(); ++c) agent.Teach(split.taught[c], taught[c]);
    // The same agent with its own unknown threshold: the oracle of UnknownRule's spreads.
    learning::AgentParams with_threshold = params;
    with_threshold.unknown_threshold = 2.0;
    learning::Agent oracle(with_threshold, pool);
    for (std::size_t c = 0; c < taught.size(); ++c) oracle.Teach(split.taught[c], taught[c]);

    std::vector<features::ViewFeatures> known, unknown;
    for (const auto& category : split.taught) {
        for (int i = 4; i < 30; i += 5) known.push_back(Features(root, category, i));
    }
    for (const auto& category : split.held_out) {
        for (int i = 4; i < 30; i += 5) unknown.push_back(Features(root, category, i));
    }
    std::vector<learning::Recognition> known_answers, unknown_answers;
    for (const auto& view : known) known_answers.push_back(agent.Recognize(view));
    for (const auto& view : unknown) unknown_answers.push_back(agent.Recognize(view));

    const UnknownRule two(agent, 2.0);
    for (std::size_t v = 0; v < known.size(); ++v) {
        EXPECT_EQ(two.Apply(known_answers[v]).category, oracle.Recognize(known[v]).category);
    }
    for (std::size_t v = 0; v < unknown.size(); ++v) {
        EXPECT_EQ(two.Apply(unknown_answers[v]).category, oracle.Recognize(unknown[v]).category);
    }

    std::printf("threshold  unknown rejected  known rejected  known accuracy\n");
    double previous_unknown = 1.0, previous_known = 1.0, best_gap = 0.0;
    for (const double threshold : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0}) {
        const UnknownRule rule(agent, threshold);
        int unknown_rejected = 0, known_rejected = 0, known_correct = 0;
        for (const auto& answer : unknown_answers) {
            unknown_rejected += rule.Apply(answer).category == learning::kUnknown ? 1 : 0;
        }
        for (std::size_t v = 0; v < known_answers.size(); ++v) {
            const auto answer = rule.Apply(known_answers[v]);
            known_rejected += answer.category == learning::kUnknown ? 1 : 0;
            known_correct += answer.category == split.taught[v / 6] ? 1 : 0;
        }
        const double u =
            static_cast<double>(unknown_rejected) / static_cast<double>(unknown_answers.size());
        const double k =
            static_cast<double>(known_rejected) / static_cast<double>(known_answers.size());
        std::printf("%9.1f %17.2f %15.2f %15.2f\n", threshold, u, k,
                    static_cast<double>(known_correct) / static_cast<double>(known_answers.size()));
        EXPECT_LE(u, previous_unknown);
        EXPECT_LE(k, previous_known);
        previous_unknown = u;
        previous_known = k;
        best_gap = std::max(best_gap, u - k);
    }
    // Some threshold separates never-taught categories from taught ones.
    EXPECT_GE(best_gap, 0.2);
    EXPECT_THROW(UnknownRule(agent, -1.0), InvalidArgument);
}

// RecognizeObjects (features and answer per object, in parallel over the objects) equals
// ObjectFeatures followed by Recognize one object at a time, bit for bit, on 1 and 2 threads.
TEST(RecognizeObjects, EqualsFeaturesThenRecognizeOneByOne) {
    const auto root = OE3D_DATA_OR_SKIP("restaurant20");
    const auto scene_path = OE3D_DATA_OR_SKIP("mosd_learn/learn33.pcd");
    learning::AgentParams params;
    params.method.method = "bow";
    std::vector<std::vector<features::ViewFeatures>> taught;
    std::vector<FeatureMatrix> pool_parts;
    Eigen::Index rows = 0;
    const std::vector<std::string> categories = {"bowl", "mug", "cocacola", "juice"};
    for (const auto& category : categories) {
        taught.emplace_back();
        for (int i = 0; i < 2; ++i) {
            taught.back().push_back(Features(root, category, i));
            pool_parts.push_back(taught.back().back().spin_images);
            rows += pool_parts.back().rows();
        }
    }
    FeatureMatrix pool(rows, pool_parts.front().cols());
    Eigen::Index row = 0;
    for (const auto& part : pool_parts) {
        pool.middleRows(row, part.rows()) = part;
        row += part.rows();
    }
    learning::Agent agent(params, pool);
    for (std::size_t c = 0; c < taught.size(); ++c) agent.Teach(categories[c], taught[c]);

    const auto segmentation = SegmentTableTop(io::LoadCloud(scene_path), SegmentationParams{});
    ASSERT_GE(segmentation.objects.size(), 5u);
    const auto extraction = agent.params().Extraction();
    const auto views = ObjectFeatures(segmentation, extraction, 1);
    for (const int threads : {1, 2}) {
        SCOPED_TRACE(threads);
        const auto answers = RecognizeObjects(segmentation, agent, extraction, threads);
        ASSERT_EQ(answers.size(), views.size());
        for (std::size_t o = 0; o < views.size(); ++o) {
            EXPECT_EQ(answers[o].features.spin_images, views[o].spin_images);
            EXPECT_EQ(answers[o].features.keypoints, views[o].keypoints);
            const auto expected = agent.Recognize(views[o]);
            EXPECT_EQ(answers[o].recognition.category, expected.category);
            EXPECT_EQ(answers[o].recognition.distance, expected.distance);
            ASSERT_EQ(answers[o].recognition.ranking.size(), expected.ranking.size());
            for (std::size_t r = 0; r < expected.ranking.size(); ++r) {
                EXPECT_EQ(answers[o].recognition.ranking[r].category, expected.ranking[r].category);
                EXPECT_EQ(answers[o].recognition.ranking[r].distance, expected.ranking[r].distance);
            }
        }
    }
}

}  // namespace
}  // namespace oe3d::scene
