// The esf method on real views: restaurant20 (20 categories), one physical object per category
// held out, the others taught; the ESF of every view computed with the default EsfParams. ESF
// alone reached 0.796 object-held-out 5-fold in an independent prototype
// (../shared/REFERENCE-FIGURES.md); chance is 0.05.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <set>

#include "oe3d/core/parallel.h"
#include "oe3d/features/esf.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/learning/agent.h"
#include "test_data.h"

namespace oe3d::learning {
namespace {

TEST(EsfMethodTest, RecognisesHeldOutObjectsOfRestaurant20WellAboveChance) {
    const auto root = OE3D_DATA_OR_SKIP("restaurant20");
    const io::Dataset dataset = io::LoadDataset(root);
    ASSERT_TRUE(dataset.has_instances());
    // Every second view, to keep the test short; the held-out object of a category is its
    // first instance (natural order).
    std::vector<std::size_t> chosen;
    for (std::size_t v = 0; v < dataset.views.size(); v += 2) chosen.push_back(v);
    std::vector<features::ViewFeatures> views(chosen.size());
    const features::EsfParams esf;
    ParallelForDynamic(chosen.size(), 0, [&](std::size_t k) {
        views[k].esf = features::Esf(io::LoadCloud(dataset.views[chosen[k]].path), esf);
    });
    std::map<int, std::string> held_out;
    for (const auto& view : dataset.views) held_out.emplace(view.category, view.instance);

    AgentParams params;
    params.method.method = "esf";
    Agent agent(params, FeatureMatrix());
    std::map<int, std::vector<features::ViewFeatures>> taught;
    std::vector<std::pair<int, const features::ViewFeatures*>> tests;
    for (std::size_t k = 0; k < chosen.size(); ++k) {
        const auto& view = dataset.views[chosen[k]];
        if (view.instance == held_out[view.category]) {
            tests.emplace_back(view.category, &views[k]);
        } else {
            taught[view.category].push_back(views[k]);
        }
    }
    for (const auto& [category, category_views] : taught) {
        agent.Teach(dataset.categories[category], category_views);
    }
    int correct = 0;
    for (const auto& [category, view] : tests) {
        correct += agent.Recognize(*view).category == dataset.categories[category] ? 1 : 0;
    }
    const double accuracy = static_cast<double>(correct) / static_cast<double>(tests.size());
    std::printf("esf, one object per category held out: %d of %zu = %.3f\n", correct, tests.size(),
                accuracy);
    EXPECT_GE(tests.size(), 100u);
    EXPECT_GE(accuracy, 0.72);  // measured 0.783 (94 of 120); chance 0.05

    // The ESF channel on the same views: esf_weight on a method that compares ESF adds the
    // same ranking information; with the esf method and its own channel the answers are
    // those of the method alone, d / s_shape + w d / s_esf being a monotone function of d.
    AgentParams channel = params;
    channel.esf_weight = 0.5;
    Agent with_channel(channel, FeatureMatrix());
    for (const auto& [category, category_views] : taught) {
        with_channel.Teach(dataset.categories[category], category_views);
    }
    for (const auto& [category, view] : tests) {
        EXPECT_EQ(with_channel.Recognize(*view).category, agent.Recognize(*view).category);
    }
}

}  // namespace
}  // namespace oe3d::learning
