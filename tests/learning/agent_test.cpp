#include "oe3d/learning/agent.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <thread>

#include "../representation/synthetic_data.h"
#include "learning/agent_probe.h"
#include "legacy_agent.h"
#include "oe3d/core/error.h"
#include "oe3d/learning/presets.h"
#include "oe3d/representation/distance.h"

namespace oe3d::learning {
namespace {

using detail::AgentProbe;
using oe3d::testing::SyntheticCategories;

constexpr int kRows = 30;

AgentParams SmallParams(const std::string& method) {
    AgentParams params;
    params.features.image_width = 4;  // 45 bins, as the synthetic data
    params.method.method = method;
    params.method.shared_words = 20;
    params.method.topics = 8;
    params.method.specific_words = 10;
    params.method.gibbs_iterations = 20;
    params.method.rejuvenation_tokens = 200;
    params.method.kmeans_iterations = 30;
    return params;
}

features::ViewFeatures ToView(FeatureMatrix spins, Vector colour = {}) {
    features::ViewFeatures view = oe3d::testing::AsView(std::move(spins));  // with an ESF
    view.colour = std::move(colour);
    return view;
}

std::vector<features::ViewFeatures> ToViews(std::vector<FeatureMatrix> spins) {
    std::vector<features::ViewFeatures> views;
    for (auto& s : spins) views.push_back(ToView(std::move(s)));
    return views;
}

// Views with colour histograms that differ between views and categories (so that the saved
// distance scales matter): bin b of view i of `category` is 1 + (category * step + 3 i + b) % mod,
// normalised.
std::vector<features::ViewFeatures> ColouredViews(std::vector<FeatureMatrix> spins, int category,
                                                  int step, int mod) {
    std::vector<features::ViewFeatures> views;
    for (std::size_t i = 0; i < spins.size(); ++i) {
        Vector colour(8);
        for (int b = 0; b < 8; ++b) {
            colour[b] =
                1.0f + static_cast<float>((category * step + static_cast<int>(i) * 3 + b) % mod);
        }
        views.push_back(ToView(std::move(spins[i]), colour / colour.sum()));
    }
    return views;
}

// Teaches mug, bowl and plate three coloured views each (ColouredViews(step, mod)).
void TeachThreeColoured(Agent& agent, SyntheticCategories& views, int step, int mod) {
    const char* names[] = {"mug", "bowl", "plate"};
    for (int c = 0; c < 3; ++c) {
        agent.Teach(names[c], ColouredViews(views.Views(c, 3, kRows), c, step, mod));
    }
}

// What a memory keeps of an agent: Save's state and SaveCaches'.
struct SavedAgent {
    std::vector<std::uint8_t> state;
    std::vector<std::uint8_t> caches;
};

SavedAgent SaveForMemory(const Agent& agent) {
    ByteWriter state;
    agent.Save(state);
    ByteWriter caches;
    agent.SaveCaches(caches);
    return {state.Release(), caches.Release()};
}

// Agent::LoadWithoutFeatures of `saved`, which must read both to their end. It asks for the
// caches once, after it read the whole state (a memory reads them meanwhile), and not at all
// when its method cannot recognize without the features.
std::optional<Agent> RestoreWithoutFeatures(const SavedAgent& saved, std::vector<int> counts) {
    ByteReader state(saved.state, "state");
    ByteReader caches(saved.caches, "caches");
    int asked = 0;
    const auto source = [&]() -> ByteReader& {
        ++asked;
        EXPECT_TRUE(state.AtEnd());
        return caches;
    };
    auto agent = Agent::LoadWithoutFeatures(state, source, counts);
    EXPECT_EQ(asked, agent.has_value() ? 1 : 0);
    if (agent.has_value()) {
        EXPECT_TRUE(state.AtEnd());
        EXPECT_TRUE(caches.AtEnd());
    }
    return agent;
}

// The median, the mean of the two middle values for an even count (as the agent's scales).
double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Calls pair(c, i, j, shape) for every ordered pair of distinct instances i, j of each of the
// agent's categories c, shape the method's distance between them.
template <typename Pair>
void ForEachWithinCategoryPair(const Agent& agent, Pair pair) {
    const auto& method = agent.method();
    for (int c = 0; c < method.NumCategories(); ++c) {
        for (int i = 0; i < method.NumInstances(c); ++i) {
            const auto d = method.Distances(method.Instance(c, i));
            for (int j = 0; j < method.NumInstances(c); ++j) {
                if (j != i) pair(c, i, j, d[c][j]);
            }
        }
    }
}

// Expects every category's distance in `result` (categories "a" = 0 and "b" = 1) to be the least
// over its `instances` instances i of value(c, i).
template <typename Value>
void ExpectLeastOverInstances(const Recognition& result, int instances, Value value) {
    for (const auto& score : result.ranking) {
        const int c = score.category == "a" ? 0 : 1;
        double best = std::numeric_limits<double>::infinity();
        for (int i = 0; i < instances; ++i) best = std::min(best, value(c, i));
        EXPECT_NEAR(score.distance, best, 1e-12) << score.category;
    }
}

class AgentTest : public ::testing::Test {
  protected:
    AgentTest() : data_(3, 4, 17), pool_(data_.Pool(6, kRows)) {}

    Agent Taught(const AgentParams& params) {
        Agent agent(params, pool_);
        const char* names[] = {"mug", "bowl", "plate"};
        SyntheticCategories views(3, 4, 17);
        (void)views.Pool(6, kRows);
        for (int c = 0; c < 3; ++c) agent.Teach(names[c], ToViews(views.Views(c, 3, kRows)));
        return agent;
    }

    SyntheticCategories data_;
    FeatureMatrix pool_;
};

TEST_F(AgentTest, UnknownWithNoCategory) {
    Agent agent(SmallParams("bow"), pool_);
    const auto result = agent.Recognize(ToView(data_.View(0, kRows)));
    EXPECT_EQ(result.category, kUnknown);
    EXPECT_TRUE(result.ranking.empty());
    EXPECT_EQ(agent.TotalInstances(), 0);
}

TEST_F(AgentTest, RecognisesAndRanksEveryCategory) {
    for (const auto& method : representation::MethodNames()) {
        Agent agent = Taught(SmallParams(method));
        const char* names[] = {"mug", "bowl", "plate"};
        for (int c = 0; c < 3; ++c) {
            const auto view = ToView(data_.View(c, kRows));
            const auto result = agent.Recognize(view);
            EXPECT_EQ(result.category, names[c]) << method;
            ASSERT_EQ(result.ranking.size(), 3u);
            EXPECT_EQ(result.ranking.front().category, result.category);
            EXPECT_EQ(result.ranking.front().distance, result.distance);
            for (std::size_t r = 1; r < 3; ++r) {
                EXPECT_LE(result.ranking[r - 1].distance, result.ranking[r].distance);
            }
            // The OCD is the least distance to the category's instances.
            const auto d = agent.method().Distances(view);
            const auto names_now = agent.Categories();
            for (const auto& score : result.ranking) {
                const auto index = std::find(names_now.begin(), names_now.end(), score.category) -
                                   names_now.begin();
                EXPECT_EQ(score.distance, *std::min_element(d[index].begin(), d[index].end()));
            }
        }
    }
}

TEST_F(AgentTest, KNearestIsTheMeanOfTheKLeast) {
    auto params = SmallParams("bow");
    params.k = 2;
    Agent agent = Taught(params);
    const auto view = ToView(data_.View(1, kRows));
    const auto result = agent.Recognize(view);
    auto d = agent.method().Distances(view);
    const auto names = agent.Categories();
    for (const auto& score : result.ranking) {
        const auto c = std::find(names.begin(), names.end(), score.category) - names.begin();
        std::sort(d[c].begin(), d[c].end());
        EXPECT_DOUBLE_EQ(score.distance, (d[c][0] + d[c][1]) / 2.0);
    }
}

TEST_F(AgentTest, CorrectForgetAndRename) {
    Agent agent = Taught(SmallParams("hybrid"));
    EXPECT_EQ(agent.InstanceCount("bowl"), 3);
    agent.Correct(ToView(data_.View(1, kRows)), "bowl");
    EXPECT_EQ(agent.InstanceCount("bowl"), 4);
    agent.Correct(ToView(data_.View(2, kRows)), "cup");
    EXPECT_EQ(agent.Categories(), (std::vector<std::string>{"mug", "bowl", "plate", "cup"}));
    EXPECT_EQ(agent.TotalInstances(), 11);
    agent.Forget("mug");
    EXPECT_EQ(agent.Categories(), (std::vector<std::string>{"bowl", "plate", "cup"}));
    EXPECT_EQ(agent.InstanceCount("mug"), 0);
    agent.Rename("plate", "dish");
    EXPECT_EQ(agent.Categories(), (std::vector<std::string>{"bowl", "dish", "cup"}));
    EXPECT_EQ(agent.Recognize(ToView(data_.View(1, kRows))).category, "bowl");
    EXPECT_THROW(agent.Forget("mug"), InvalidArgument);
    EXPECT_THROW(agent.Rename("dish", "bowl"), InvalidArgument);
    EXPECT_THROW(agent.Rename("nothing", "x"), InvalidArgument);
    EXPECT_THROW(agent.Teach("bowl", {}), InvalidArgument);
    EXPECT_THROW(agent.Teach(kUnknown, ToViews(data_.Views(0, 1, kRows))), InvalidArgument);
    agent.UpdateTopics();
    EXPECT_EQ(agent.Recognize(ToView(data_.View(1, kRows))).category, "bowl");
}

TEST_F(AgentTest, ColourScalesMatchADirectComputation) {
    auto params = SmallParams("bow");
    params.colour_weight = 0.3;
    Agent agent(params, pool_);
    Rng rng(5);
    auto colour = [&rng]() {
        Vector h(12);
        for (auto& v : h) v = static_cast<float>(rng.Uniform());
        return Vector(h / h.sum());
    };
    std::vector<std::vector<Vector>> colours(2);
    for (int c = 0; c < 2; ++c) {
        std::vector<features::ViewFeatures> views;
        for (int i = 0; i < 4; ++i) {
            // One view without colour: it contributes no colour term.
            views.push_back(ToView(data_.View(c, kRows), i == 3 ? Vector() : colour()));
            colours[c].push_back(views.back().colour);
        }
        agent.Teach(c == 0 ? "a" : "b", views);
    }
    // Direct: the median, over every ordered pair of distinct instances of one category, of
    // each channel's distance.
    const auto& method = agent.method();
    std::vector<double> shape_pairs, colour_pairs;
    ForEachWithinCategoryPair(agent, [&](int c, int i, int j, double shape) {
        shape_pairs.push_back(shape);
        const Vector& a = colours[c][i];
        const Vector& b = colours[c][j];
        if (a.size() > 0 && b.size() > 0) {
            colour_pairs.push_back(representation::ChiSquared({a.data(), 12}, {b.data(), 12}));
        }
    });
    const double s_shape = Median(shape_pairs);
    const double s_colour = Median(colour_pairs);
    ASSERT_GT(s_shape, 0.0);
    ASSERT_GT(s_colour, 0.0);
    const auto target = ToView(data_.View(0, kRows), colour());
    const auto result = agent.Recognize(target);
    const auto d = method.Distances(target);
    ExpectLeastOverInstances(result, 4, [&](int c, int i) {
        double value = d[c][i] / s_shape;
        if (colours[c][i].size() > 0) {
            value +=
                0.3 *
                representation::ChiSquared({target.colour.data(), 12}, {colours[c][i].data(), 12}) /
                s_colour;
        }
        return value;
    });
}

// Beyond 2^17 within-category pairs the scales come from a seeded sample of each category's
// instances (half of them here, 2 x 145,260 pairs being within 2^18): deterministic, close to
// the exact medians, the same recognition distances as an agent built the same way; below it,
// exactly every pair (ComputeScales(budget) both ways).
TEST_F(AgentTest, ScalesBeyondThePairBudgetAreASeededSampleCloseToTheExactOnes) {
    auto params = SmallParams("bow");
    params.colour_weight = 0.3;
    params.unknown_threshold = 2.0;
    auto build = [&] {
        Agent agent(params, pool_);
        Rng rng(9);
        SyntheticCategories views(2, 4, 31);
        for (int c = 0; c < 2; ++c) {
            std::vector<features::ViewFeatures> taught;
            for (int i = 0; i < 270; ++i) {
                Vector h(12);
                for (auto& v : h) v = static_cast<float>(rng.Uniform());
                taught.push_back(ToView(views.View(c, kRows), Vector(h / h.sum())));
            }
            agent.Teach(c == 0 ? "a" : "b", taught);  // 2 x 270 x 269 = 145,260 pairs
        }
        return agent;
    };
    const Agent agent = build();
    const auto sampled = agent.Scales();
    EXPECT_TRUE(sampled.sampled);
    const auto exact = AgentProbe::ComputeScales(agent, std::int64_t{1} << 20);
    EXPECT_FALSE(exact.sampled);
    EXPECT_NEAR(sampled.shape / exact.shape, 1.0, 0.02);
    EXPECT_NEAR(sampled.colour / exact.colour, 1.0, 0.02);
    ASSERT_EQ(sampled.category_spread.size(), 2u);
    for (int c = 0; c < 2; ++c) {
        EXPECT_NEAR(sampled.category_spread[c] / exact.category_spread[c], 1.0, 0.05);
    }
    // The same as what ComputeScales gives with the agent's budget, and seeded.
    const auto again = AgentProbe::ComputeScales(agent, std::int64_t{1} << 17);
    EXPECT_EQ(again.shape, sampled.shape);
    EXPECT_EQ(again.colour, sampled.colour);
    EXPECT_EQ(again.category_spread, sampled.category_spread);
    // One more view of "a" keeps the sampling level: only "a" is compared again, and the scales
    // are those of a fresh computation.
    Agent grown = build();
    EXPECT_EQ(AgentProbe::Scales(grown).recomputed, 2);
    Vector h = Vector::Ones(12) / 12.0f;
    const auto extra = ToView(SyntheticCategories(2, 4, 31).View(0, kRows), h);
    grown.Teach("a", std::span(&extra, 1));
    const auto kept = AgentProbe::Scales(grown);
    EXPECT_TRUE(kept.sampled);
    EXPECT_EQ(kept.recomputed, 1);
    const auto fresh = AgentProbe::ComputeScales(grown, std::int64_t{1} << 17);
    EXPECT_EQ(kept.shape, fresh.shape);
    EXPECT_EQ(kept.colour, fresh.colour);
    EXPECT_EQ(kept.category_spread, fresh.category_spread);

    const Agent twin = build();
    Vector colour = Vector::Ones(12) / 12.0f;
    const auto target = ToView(data_.View(0, kRows), colour);
    const auto x = agent.Recognize(target);
    const auto y = twin.Recognize(target);
    ASSERT_EQ(x.ranking.size(), y.ranking.size());
    for (std::size_t r = 0; r < x.ranking.size(); ++r) {
        EXPECT_EQ(x.ranking[r].distance, y.ranking[r].distance);
    }
}

// The scales' within-category distances are kept (and saved in the caches): a change compares
// again only the categories it changed when the method's changes stay within a category (bow,
// esf, race), every category when they move something shared (generic's topics), and the
// scales are bit for bit those of a fresh computation either way.
TEST_F(AgentTest, AChangeComparesAgainOnlyTheCategoriesItChanged) {
    auto coloured = [](std::vector<FeatureMatrix> spins, int category) {
        return ColouredViews(std::move(spins), category, 5, 7);
    };
    const auto expect_fresh = [](const Agent& agent) {
        const auto kept = agent.Scales();
        const auto fresh = AgentProbe::ComputeScales(agent, std::int64_t{1} << 17);
        EXPECT_EQ(kept.shape, fresh.shape);
        EXPECT_EQ(kept.colour, fresh.colour);
        EXPECT_EQ(kept.category_spread, fresh.category_spread);
        EXPECT_EQ(fresh.recomputed, static_cast<int>(fresh.category_spread.size()));
    };
    for (const std::string method : {"bow", "esf", "race", "generic"}) {
        SCOPED_TRACE(method);
        const bool local = method != "generic";
        auto params = SmallParams(method);
        params.colour_weight = 0.3;
        params.unknown_threshold = 2.0;
        Agent agent(params, pool_);
        SyntheticCategories views(3, 4, 29);
        TeachThreeColoured(agent, views, 5, 7);
        EXPECT_EQ(AgentProbe::Scales(agent).recomputed, 3);
        EXPECT_EQ(AgentProbe::Scales(agent).recomputed, 3);  // the same scales, not computed again
        agent.Teach("bowl", coloured(views.Views(1, 2, kRows), 1));
        EXPECT_EQ(AgentProbe::Scales(agent).recomputed, local ? 1 : 3);
        expect_fresh(agent);
        agent.Teach("cup", coloured(views.Views(0, 2, kRows), 0));
        EXPECT_EQ(AgentProbe::Scales(agent).recomputed, local ? 1 : 4);
        expect_fresh(agent);
        agent.Forget("mug");
        EXPECT_EQ(AgentProbe::Scales(agent).recomputed, local ? 0 : 3);
        expect_fresh(agent);
        if (method == "race") continue;  // restored from its spin images, not its caches

        // Restored from what a memory keeps, the kept distances come back with the scales.
        const SavedAgent saved = SaveForMemory(agent);
        auto light = RestoreWithoutFeatures(saved, {5, 3, 2});
        ASSERT_TRUE(light.has_value());
        for (const int c : light->FeaturesNeededToTeach("plate")) {
            std::vector<features::ViewFeatures> stored;
            for (int i = 0; i < agent.method().NumInstances(c); ++i) {
                stored.push_back(agent.method().Instance(c, i));
            }
            light->AttachFeatures(c, std::move(stored));
        }
        const auto more = coloured(views.Views(2, 1, kRows), 2);
        agent.Teach("plate", more);
        light->Teach("plate", more);
        EXPECT_EQ(AgentProbe::Scales(*light).recomputed, local ? 1 : 3);
        EXPECT_EQ(light->Scales().category_spread, agent.Scales().category_spread);
        expect_fresh(*light);
    }
}

// Caches of version 3 (scales without the distances they were taken from) restore as they were
// and are written back (in the current version) without distances; the first change compares
// every category and writes the same bytes as an agent that was never restored.
TEST_F(AgentTest, ScalesCachedWithoutTheirDistancesAreComparedAtTheFirstChange) {
    auto params = SmallParams("bow");
    params.colour_weight = 0.3;
    Agent agent(params, pool_);
    SyntheticCategories views(3, 4, 29);
    const char* names[] = {"mug", "bowl", "plate"};
    for (int c = 0; c < 3; ++c) {
        agent.Teach(names[c], ColouredViews(views.Views(c, 3, kRows), c, 5, 7));
    }
    const SavedAgent saved = SaveForMemory(agent);
    // Version 3 bytes from version 5's: version 1's header (no ESF or size channel), the scales,
    // and the method's caches (written after them, so that they lie aligned as a save aligns
    // them).
    SavedAgent old = saved;
    {
        ByteReader in(saved.caches, "caches");
        ASSERT_EQ(in.ExpectHeader("OEAC", 5), 5u);
        ASSERT_EQ(in.Get<std::uint64_t>(), 1u);  // the channels: colour
        ASSERT_EQ(in.GetString(), "colour");
        ASSERT_EQ(in.Get<std::uint8_t>(), 3);  // the scales and the within-category distances
        const auto shape = in.Get<double>();
        const auto colour = in.Get<double>();
        const auto spreads = in.GetArray<double>();
        for (int c = 0; c < 3; ++c) {
            in.Get<std::uint32_t>();
            in.GetArray<std::int32_t>();
            in.SkipArray<double>();         // shape, sorted
            in.SkipArray<double>();         // colour, sorted
            in.SkipArray<std::uint32_t>();  // each row's nearest
            in.SkipArray<double>();
        }
        ByteWriter out;
        out.Header("OEAC", 1);
        out.Put<std::uint8_t>(1);
        out.Put<double>(shape);
        out.Put<double>(colour);
        out.PutArray<double>(spreads);
        agent.method().SaveCaches(out);
        old.caches = out.Release();
    }
    auto light = RestoreWithoutFeatures(old, {3, 3, 3});
    ASSERT_TRUE(light.has_value());
    EXPECT_EQ(AgentProbe::Scales(*light).recomputed, 0);
    EXPECT_EQ(light->Scales().category_spread, agent.Scales().category_spread);
    // Written back with the scales alone, which restore as they were once more.
    auto again = RestoreWithoutFeatures({old.state, SaveForMemory(*light).caches}, {3, 3, 3});
    ASSERT_TRUE(again.has_value());
    EXPECT_EQ(AgentProbe::Scales(*again).recomputed, 0);
    EXPECT_EQ(again->Scales().category_spread, agent.Scales().category_spread);
    const auto more = ColouredViews(views.Views(1, 2, kRows), 1, 5, 7);
    agent.Teach("bowl", more);
    light->Teach("bowl", more);
    EXPECT_EQ(AgentProbe::Scales(*light).recomputed, 3);
    EXPECT_EQ(SaveForMemory(*light).caches, SaveForMemory(agent).caches);
}

// Without channels nothing reads the colour histograms: the state leaves them out. A version 1
// state that holds them restores the same agent, and is written back without them (the bytes of
// an agent that was never restored); with the colour channel on they are kept.
TEST_F(AgentTest, StatesLeaveOutTheColourHistogramsNoChannelReads) {
    SyntheticCategories views(3, 4, 31);
    const char* names[] = {"mug", "bowl", "plate"};
    std::vector<std::vector<features::ViewFeatures>> taught(3);
    Agent agent(SmallParams("bow"), pool_);
    for (int c = 0; c < 3; ++c) {
        taught[c] = ColouredViews(views.Views(c, 3, kRows), c, 5, 7);
        agent.Teach(names[c], taught[c]);
    }
    const SavedAgent saved = SaveForMemory(agent);
    // Version 1 bytes from version 5's: no record of channels, each category's colour
    // histograms after its count.
    SavedAgent old = saved;
    {
        ByteReader in(saved.state, "state");
        ASSERT_EQ(in.ExpectHeader("OEAG", 5), 5u);
        ByteWriter out;
        out.Header("OEAG", 1);
        const auto fields = in.Get<std::uint64_t>();
        out.Put<std::uint64_t>(fields);
        for (std::uint64_t f = 0; f < 2 * fields; ++f) out.PutString(in.GetString());
        ASSERT_EQ(in.Get<std::uint64_t>(), 0u);  // the channels: none
        out.Put<std::uint64_t>(in.Get<std::uint64_t>());
        for (int c = 0; c < 3; ++c) {
            out.PutString(in.GetString());
            out.Put<std::uint64_t>(in.Get<std::uint64_t>());
            for (const auto& view : taught[c]) out.PutVector(view.colour);
        }
        out.PutBytes(std::span(saved.state).subspan(in.offset()));
        old.state = out.Release();
    }
    // The nine colour histograms, less version 5's record of no channel (a count, 0).
    EXPECT_EQ(old.state.size() + sizeof(std::uint64_t) - saved.state.size(),
              9 * (sizeof(std::uint64_t) + 8 * sizeof(float)));
    auto light = RestoreWithoutFeatures(old, {3, 3, 3});
    ASSERT_TRUE(light.has_value());
    for (int c = 0; c < 3; ++c) {
        const auto target = ToView(views.View(c, kRows));
        const auto a = agent.Recognize(target);
        const auto b = light->Recognize(target);
        EXPECT_EQ(a.category, b.category);
        EXPECT_EQ(a.distance, b.distance);
    }
    EXPECT_EQ(SaveForMemory(*light).state, saved.state);

    auto coloured = SmallParams("bow");
    coloured.colour_weight = 0.3;
    Agent with_colour(coloured, pool_);
    for (int c = 0; c < 3; ++c) with_colour.Teach(names[c], taught[c]);
    const SavedAgent kept = SaveForMemory(with_colour);
    ByteReader in(kept.state, "state");
    EXPECT_EQ(in.ExpectHeader("OEAG", 5), 5u);
    EXPECT_EQ(in.Get<std::uint64_t>(), with_colour.params().Fields().size());
    for (std::size_t f = 0; f < 2 * with_colour.params().Fields().size(); ++f) in.GetString();
    EXPECT_EQ(in.Get<std::uint64_t>(), 1u);  // the channels: colour
    EXPECT_EQ(in.GetString(), "colour");
    auto restored = RestoreWithoutFeatures(kept, {3, 3, 3});
    ASSERT_TRUE(restored.has_value());
    EXPECT_EQ(SaveForMemory(*restored).state, kept.state);
}

// States and caches written before the record of channels (versions 1-4) load as the agent
// they were written from: the same answers bit for bit and the same scales, and saved again
// the bytes that agent saves (caches without their distances, after the same teach).
TEST_F(AgentTest, EveryEarlierVersionLoadsAsTheAgentItWasWrittenFrom) {
    struct Case {
        const char* name;
        double colour, esf, size, unknown;
    };
    const Case cases[] = {
        {"colour: state v1", 0.3, 0.0, 0.0, 0.0},
        {"colour and ESF: state v2", 0.3, 0.4, 0.0, 0.0},
        {"every channel: state v3", 0.3, 0.4, 0.5, 2.0},
        {"colour and size: state v3", 0.3, 0.0, 0.5, 0.0},
        {"the unknown threshold alone: state v4", 0.0, 0.0, 0.0, 2.0},
    };
    const auto coloured = [](std::vector<FeatureMatrix> spins, int category) {
        auto views = ColouredViews(std::move(spins), category, 5, 7);
        for (std::size_t i = 0; i < views.size(); ++i) {
            views[i].radius = i == 1 ? 0.0f : 0.03f + 0.01f * static_cast<float>(category + i);
        }
        return views;
    };
    for (const std::string method : {"bow", "hybrid"}) {
        for (const auto& test : cases) {
            SCOPED_TRACE(method + ", " + test.name);
            auto params = SmallParams(method);
            params.colour_weight = test.colour;
            params.esf_weight = test.esf;
            params.size_weight = test.size;
            params.unknown_threshold = test.unknown;
            SyntheticCategories views(3, 4, 29);
            std::vector<std::vector<features::ViewFeatures>> taught;
            for (int c = 0; c < 3; ++c) taught.push_back(coloured(views.Views(c, 3, kRows), c));
            const auto more = coloured(views.Views(1, 2, kRows), 1);
            const char* names[] = {"mug", "bowl", "plate"};
            const auto build = [&] {
                Agent agent(params, pool_);
                for (int c = 0; c < 3; ++c) agent.Teach(names[c], taught[c]);
                return agent;
            };
            const auto expect_same = [&](const Agent& a, const Agent& b) {
                for (int c = 0; c < 3; ++c) {
                    auto target = coloured({data_.View(c, kRows)}, c).front();
                    target.radius = 0.05f;
                    const auto x = a.Recognize(target);
                    const auto y = b.Recognize(target);
                    EXPECT_EQ(x.category, y.category);
                    ASSERT_EQ(x.ranking.size(), y.ranking.size());
                    for (std::size_t r = 0; r < x.ranking.size(); ++r) {
                        EXPECT_EQ(x.ranking[r].distance, y.ranking[r].distance);
                    }
                }
                const auto s = a.Scales();
                const auto t = b.Scales();
                EXPECT_EQ(s.shape, t.shape);
                EXPECT_EQ(s.colour, t.colour);
                EXPECT_EQ(s.esf, t.esf);
                EXPECT_EQ(s.size, t.size);
                EXPECT_EQ(s.category_spread, t.category_spread);
            };
            const std::uint32_t state_version = testing::LegacyStateVersion(params);
            // Load, with the features.
            {
                const Agent agent = build();
                const auto old = testing::LegacyState(agent, state_version);
                ByteReader in(old, "state");
                const Agent loaded = Agent::Load(in, taught);
                EXPECT_TRUE(in.AtEnd());
                expect_same(agent, loaded);
                EXPECT_EQ(SaveForMemory(loaded).state, SaveForMemory(agent).state);
            }
            // LoadWithoutFeatures, with the caches of each version.
            for (const std::uint32_t caches_version :
                 {state_version == 4 ? 1u : state_version, 4u}) {
                SCOPED_TRACE("caches v" + std::to_string(caches_version));
                Agent agent = build();
                const SavedAgent now = SaveForMemory(agent);
                const SavedAgent old = {testing::LegacyState(agent, state_version),
                                        testing::LegacyCaches(agent, caches_version)};
                auto light = RestoreWithoutFeatures(old, {3, 3, 3});
                ASSERT_TRUE(light.has_value());
                expect_same(agent, *light);
                EXPECT_EQ(AgentProbe::Scales(*light).recomputed, 0);
                const SavedAgent again = SaveForMemory(*light);
                EXPECT_EQ(again.state, now.state);
                if (caches_version == 4) {
                    EXPECT_EQ(again.caches, now.caches);
                }
                for (const int c : light->FeaturesNeededToTeach("bowl"))
                    light->AttachFeatures(c, taught[c]);
                agent.Teach("bowl", more);
                light->Teach("bowl", more);
                expect_same(agent, *light);
                EXPECT_EQ(SaveForMemory(*light).caches, SaveForMemory(agent).caches);
            }
        }
    }
}

TEST_F(AgentTest, UnknownThresholdRejectsFarTargets) {
    auto params = SmallParams("bow");
    params.unknown_threshold = 3.0;
    Agent agent(params, pool_);
    agent.Teach("a", ToViews(data_.Views(0, 4, kRows)));
    // A known-looking target is accepted; a category never taught is rejected.
    EXPECT_EQ(agent.Recognize(ToView(data_.View(0, kRows))).category, "a");
    const auto far = agent.Recognize(ToView(data_.View(2, kRows)));
    EXPECT_EQ(far.category, kUnknown);
    ASSERT_EQ(far.ranking.size(), 1u);
    EXPECT_EQ(far.ranking[0].category, "a");
}

TEST_F(AgentTest, SaveLoadRoundTripIsExact) {
    for (const auto& method : representation::MethodNames()) {
        auto params = SmallParams(method);
        params.k = 2;
        params.colour_weight = 0.1;
        Agent agent = Taught(params);
        ByteWriter out;
        agent.Save(out);
        std::vector<std::vector<features::ViewFeatures>> views(3);
        for (int c = 0; c < 3; ++c) {
            for (int i = 0; i < agent.method().NumInstances(c); ++i) {
                views[c].push_back(ToView(agent.method().Instance(c, i).spin_images));
            }
        }
        ByteReader in(out.bytes(), "test agent");
        Agent loaded = Agent::Load(in, views);
        EXPECT_TRUE(in.AtEnd()) << method;
        EXPECT_EQ(loaded.Categories(), agent.Categories());
        EXPECT_EQ(loaded.params().Fields(), agent.params().Fields());
        for (int c = 0; c < 3; ++c) {
            const auto view = ToView(data_.View(c, kRows));
            const auto a = agent.Recognize(view);
            const auto b = loaded.Recognize(view);
            ASSERT_EQ(a.ranking.size(), b.ranking.size());
            for (std::size_t r = 0; r < a.ranking.size(); ++r) {
                EXPECT_EQ(a.ranking[r].category, b.ranking[r].category) << method;
                EXPECT_EQ(a.ranking[r].distance, b.ranking[r].distance) << method;
            }
        }
        // Mismatched instances are a FormatError.
        views.pop_back();
        ByteReader again(out.bytes(), "test agent");
        EXPECT_THROW(Agent::Load(again, views), FormatError);
    }
}

// The way a memory opens for recognition: state + caches, no spin images, nothing recomputed.
TEST_F(AgentTest, LoadWithoutFeaturesRecognizesExactlyAndNeedsSpinImagesToChange) {
    auto coloured = [](std::vector<FeatureMatrix> spins, int category) {
        return ColouredViews(std::move(spins), category, 7, 5);
    };
    for (const auto& method : representation::MethodNames()) {
        SCOPED_TRACE(method);
        auto params = SmallParams(method);
        params.k = 2;
        params.colour_weight = 0.1;
        params.unknown_threshold = 50.0;
        Agent agent(params, pool_);
        SyntheticCategories views(3, 4, 23);
        const char* names[] = {"mug", "bowl", "plate"};
        TeachThreeColoured(agent, views, 7, 5);
        const SavedAgent saved = SaveForMemory(agent);
        const std::vector<int> counts = {3, 3, 3};
        auto light = RestoreWithoutFeatures(saved, counts);
        if (method == "race") {
            EXPECT_FALSE(light.has_value());  // compares the spin images themselves
            continue;
        }
        ASSERT_TRUE(light.has_value());
        EXPECT_FALSE(light->HasFeatures());
        EXPECT_EQ(light->Categories(), agent.Categories());
        auto expect_same = [&](Agent& a, Agent& b) {
            for (int c = 0; c < 3; ++c) {
                const auto view = coloured({data_.View(c, kRows)}, c).front();
                const auto x = a.Recognize(view);
                const auto y = b.Recognize(view);
                EXPECT_EQ(x.category, y.category);
                ASSERT_EQ(x.ranking.size(), y.ranking.size());
                for (std::size_t r = 0; r < x.ranking.size(); ++r) {
                    EXPECT_EQ(x.ranking[r].category, y.ranking[r].category);
                    EXPECT_EQ(x.ranking[r].distance, y.ranking[r].distance);  // bit for bit
                }
            }
        };
        expect_same(agent, *light);

        // Without the spin images nothing that reads them can change, and they cannot be
        // handed out: a typed error, before anything changes.
        const auto more = coloured(views.Views(0, 2, kRows), 0);
        using representation::FeaturesNotAttached;
        const auto needed = light->FeaturesNeededToTeach("mug");
        // bow and esf teach from the new views alone (and their scales compare stored
        // representations); generic and hybrid recompute every stored generic histogram from
        // its spin images, lda and local-lda compare instances through their features.
        const bool reads_none = method == "bow" || method == "esf";
        EXPECT_EQ(needed.empty(), reads_none);
        if (!reads_none) {
            EXPECT_THROW(light->Teach("mug", more), FeaturesNotAttached);
        }
        EXPECT_THROW(light->UpdateTopics(), FeaturesNotAttached);
        EXPECT_THROW(light->Forget("mug"), FeaturesNotAttached);
        EXPECT_THROW(light->Rename("mug", "cup"), FeaturesNotAttached);
        EXPECT_THROW((void)light->method().Instance(0, 0), FeaturesNotAttached);
        EXPECT_EQ(light->Categories(), agent.Categories());
        EXPECT_EQ(light->TotalInstances(), 9);
        if (reads_none) {
            // It learns without them, exactly as the agent with them.
            agent.Teach("mug", more);
            light->Teach("mug", more);
            expect_same(agent, *light);
            EXPECT_TRUE(light->method().Instance(0, 3).spin_images ==
                        agent.method().Instance(0, 3).spin_images);
            EXPECT_THROW((void)light->method().Instance(0, 2), FeaturesNotAttached);
        }

        std::vector<std::vector<features::ViewFeatures>> stored(3);
        for (int c = 0; c < 3; ++c) {
            for (int i = 0; i < agent.InstanceCount(names[c]); ++i) {
                stored[c].push_back(agent.method().Instance(c, i));
            }
        }
        auto wrong = stored;
        wrong.pop_back();
        EXPECT_THROW(light->AttachFeatures(wrong), InvalidArgument);
        EXPECT_FALSE(light->HasFeatures());
        light->AttachFeatures(stored);
        EXPECT_TRUE(light->HasFeatures());
        EXPECT_THROW(light->AttachFeatures(stored), FeaturesNotAttached);
        // Given them, it continues exactly as the agent it was saved from.
        agent.Teach("mug", more);
        light->Teach("mug", more);
        agent.UpdateTopics();
        light->UpdateTopics();
        expect_same(agent, *light);

        // Caches of other instances, or cut short, are a FormatError.
        EXPECT_THROW(RestoreWithoutFeatures(saved, {3, 3, 2}), FormatError);
        SavedAgent cut = saved;
        cut.caches.resize(cut.caches.size() / 2);
        EXPECT_THROW(RestoreWithoutFeatures(cut, counts), FormatError);
    }
}

// A memory open keeps what recognition does not read (each category's colour histograms with
// the colour channel off, the methods' shared words) as it was saved and writes it back
// verbatim: saving a restored agent gives the bytes it was restored from, and after the same
// teach the bytes the original agent saves, channels on or off.
// The lifetime preset's point: restored without its spin images, an agent teaches a category
// from that category's views alone, where the paper's hybrid needs every instance's.
TEST_F(AgentTest, TheLifetimePresetTeachesFromItsOwnCategoryAlone) {
    for (const std::string preset : {"lifetime", "paper"}) {
        AgentParams params = ApplyPreset(preset, SmallParams("hybrid"));
        const Agent agent = Taught(params);
        auto light = RestoreWithoutFeatures(SaveForMemory(agent), {3, 3, 3});
        ASSERT_TRUE(light.has_value()) << preset;
        const bool lifetime = preset == "lifetime";
        const std::vector<int> all = {0, 1, 2};
        EXPECT_EQ(light->FeaturesNeededToTeach("bowl"), lifetime ? std::vector<int>{1} : all)
            << preset;
        // A new category: its first views alone, or again every instance (the topics move).
        EXPECT_EQ(light->FeaturesNeededToTeach("cup"), lifetime ? std::vector<int>{} : all)
            << preset;
    }
}

TEST_F(AgentTest, RestoredAgentSavesExactlyTheBytesOfTheOriginal) {
    auto coloured = [](std::vector<FeatureMatrix> spins, int category) {
        return ColouredViews(std::move(spins), category, 5, 7);
    };
    struct Setting {
        double colour_weight;
        double esf_weight;
        double unknown_threshold;
        double size_weight = 0.0;
    };
    for (const auto& method : representation::MethodNames()) {
        if (method == "race") continue;  // restored from its spin images, not its caches
        for (const Setting setting :
             {Setting{0.0, 0.0, 0.0}, Setting{0.1, 0.0, 0.0}, Setting{0.0, 0.2, 0.0},
              Setting{0.0, 0.0, 50.0}, Setting{0.0, 0.0, 0.0, 0.3}, Setting{0.1, 0.2, 0.0, 0.3}}) {
            SCOPED_TRACE(method + " colour " + std::to_string(setting.colour_weight) + " esf " +
                         std::to_string(setting.esf_weight) + " unknown " +
                         std::to_string(setting.unknown_threshold) + " size " +
                         std::to_string(setting.size_weight));
            auto params = SmallParams(method);
            params.colour_weight = setting.colour_weight;
            params.esf_weight = setting.esf_weight;
            params.unknown_threshold = setting.unknown_threshold;
            params.size_weight = setting.size_weight;
            Agent agent(params, pool_);
            SyntheticCategories views(3, 4, 29);
            const char* names[] = {"mug", "bowl", "plate"};
            for (int c = 0; c < 3; ++c) {
                agent.Teach(names[c], coloured(views.Views(c, 3, kRows), c));
            }
            const SavedAgent saved = SaveForMemory(agent);
            auto light = RestoreWithoutFeatures(saved, {3, 3, 3});
            ASSERT_TRUE(light.has_value());
            const SavedAgent again = SaveForMemory(*light);
            EXPECT_EQ(again.state, saved.state);
            EXPECT_EQ(again.caches, saved.caches);

            // The same teach on both (the restored one given the features it needs).
            const auto more = coloured(views.Views(1, 2, kRows), 1);
            for (const int c : light->FeaturesNeededToTeach("bowl")) {
                std::vector<features::ViewFeatures> stored;
                for (int i = 0; i < agent.InstanceCount(names[c]); ++i) {
                    stored.push_back(agent.method().Instance(c, i));
                }
                light->AttachFeatures(c, std::move(stored));
            }
            agent.Teach("bowl", more);
            light->Teach("bowl", more);
            const SavedAgent a = SaveForMemory(agent);
            const SavedAgent b = SaveForMemory(*light);
            EXPECT_EQ(b.state, a.state);
            EXPECT_EQ(b.caches, a.caches);
            const auto target = coloured({data_.View(2, kRows)}, 2).front();
            EXPECT_EQ(light->Recognize(target).distance, agent.Recognize(target).distance);
        }
    }
}

TEST_F(AgentTest, ConcurrentReadersAgree) {
    Agent agent = Taught(SmallParams("hybrid"));
    agent.Teach("mug", ToViews(data_.Views(0, 2, kRows)));  // leaves representations dirty
    const auto view = ToView(data_.View(2, kRows));
    std::vector<Recognition> results(4);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
        threads.emplace_back([&, t] { results[t] = agent.Recognize(view); });
    }
    for (auto& thread : threads) thread.join();
    for (int t = 1; t < 4; ++t) {
        EXPECT_EQ(results[t].category, results[0].category);
        EXPECT_EQ(results[t].distance, results[0].distance);
    }
}

TEST(AgentParamsTest, FieldsRoundTripAndBadValuesThrow) {
    AgentParams params;
    params.features.voxel_size = 0.013f;
    params.features.keypoint_mode = features::KeypointMode::kNearestToCentre;
    params.method.method = "race";
    params.k = 3;
    params.colour_weight = 0.1;
    AgentParams copy;
    for (const auto& [name, value] : params.Fields()) copy.Set(name, value);
    EXPECT_EQ(copy.Fields(), params.Fields());
    EXPECT_EQ(copy.features.voxel_size, 0.013f);
    EXPECT_NO_THROW(copy.Validate());
    copy.Set("threads", "2");
    EXPECT_EQ(copy.features.threads, 2);
    EXPECT_EQ(copy.method.threads, 2);

    EXPECT_THROW(copy.Set("k", "two"), InvalidArgument);
    EXPECT_THROW(copy.Set("keypoint_mode", "random"), InvalidArgument);
    EXPECT_THROW(copy.Set("nonsense", "1"), InvalidArgument);
    auto invalid = [](const char* name, const char* value) {
        AgentParams p;
        p.Set(name, value);
        EXPECT_THROW(p.Validate(), InvalidArgument) << name << "=" << value;
        EXPECT_THROW(Agent(p, FeatureMatrix()), InvalidArgument) << name << "=" << value;
    };
    invalid("k", "0");
    invalid("colour_weight", "-1");
    invalid("unknown_threshold", "-0.5");
    invalid("voxel_size", "0");
    invalid("image_width", "0");
    invalid("topics", "0");
}

// The ESF channel: d = shape / s_shape + w_colour chi2(colour) / s_colour + w_esf chi2(esf) /
// s_esf, each scale the median over ordered within-category pairs of its channel's distances.
TEST_F(AgentTest, EsfAndColourChannelsMatchADirectComputation) {
    auto params = SmallParams("bow");
    params.colour_weight = 0.3;
    params.esf_weight = 0.7;
    Agent agent(params, pool_);
    Rng rng(9);
    auto histogram = [&rng](int bins) {
        Vector h(bins);
        for (auto& v : h) v = static_cast<float>(rng.Uniform());
        return Vector(h / h.sum());
    };
    std::vector<std::vector<features::ViewFeatures>> stored(2);
    for (int c = 0; c < 2; ++c) {
        for (int i = 0; i < 4; ++i) {
            stored[c].push_back(ToView(data_.View(c, kRows), histogram(12)));
            // One view without ESF: it contributes no ESF term.
            stored[c].back().esf = i == 2 ? Vector() : histogram(640);
        }
        agent.Teach(c == 0 ? "a" : "b", stored[c]);
    }
    const auto& method = agent.method();
    auto chi2 = [](const Vector& a, const Vector& b) {
        return representation::ChiSquared({a.data(), std::size_t(a.size())},
                                          {b.data(), std::size_t(b.size())});
    };
    std::vector<double> shape_pairs, colour_pairs, esf_pairs;
    ForEachWithinCategoryPair(agent, [&](int c, int i, int j, double shape) {
        shape_pairs.push_back(shape);
        colour_pairs.push_back(chi2(stored[c][i].colour, stored[c][j].colour));
        if (i != 2 && j != 2) esf_pairs.push_back(chi2(stored[c][i].esf, stored[c][j].esf));
    });
    const double s_shape = Median(shape_pairs);
    const double s_colour = Median(colour_pairs);
    const double s_esf = Median(esf_pairs);
    ASSERT_GT(s_esf, 0.0);
    auto target = ToView(data_.View(0, kRows), histogram(12));
    target.esf = histogram(640);
    const auto result = agent.Recognize(target);
    const auto d = method.Distances(target);
    ExpectLeastOverInstances(result, 4, [&](int c, int i) {
        double value =
            d[c][i] / s_shape + 0.3 * chi2(target.colour, stored[c][i].colour) / s_colour;
        if (i != 2) value += 0.7 * chi2(target.esf, stored[c][i].esf) / s_esf;
        return value;
    });
}

// esf_weight and size_weight 0 are the agent without those channels, bit for bit, colour
// channel included, whether or not the views carry ESF histograms and radii; the memory
// records both weights like every field.
TEST_F(AgentTest, EsfAndSizeWeightZeroAreBitIdenticalToNoEsfAndNoRadius) {
    for (const auto& method : representation::MethodNames()) {
        if (method == "esf") continue;  // reads the ESF itself
        auto params = SmallParams(method);
        params.colour_weight = 0.2;
        params.unknown_threshold = 5.0;
        Agent with(params, pool_);
        Agent without(params, pool_);
        SyntheticCategories views(3, 4, 29);
        for (int c = 0; c < 3; ++c) {
            auto taught = ToViews(views.Views(c, 3, kRows));
            for (std::size_t i = 0; i < taught.size(); ++i) {
                Vector colour = Vector::Constant(6, 1.0f + static_cast<float>(c + i));
                colour[static_cast<Eigen::Index>(i)] += 3.0f;
                taught[i].colour = colour / colour.sum();
            }
            with.Teach(std::to_string(c), taught);
            for (auto& view : taught) {
                view.esf = Vector();
                view.radius = 0.0f;
            }
            without.Teach(std::to_string(c), taught);
        }
        for (int c = 0; c < 3; ++c) {
            auto target = ToView(data_.View(c, kRows), Vector::Constant(6, 1.0f / 6.0f));
            const auto x = with.Recognize(target);
            target.esf = Vector();
            target.radius = 0.0f;
            const auto y = without.Recognize(target);
            ASSERT_EQ(x.ranking.size(), y.ranking.size());
            EXPECT_EQ(x.category, y.category) << method;
            for (std::size_t r = 0; r < x.ranking.size(); ++r) {
                EXPECT_EQ(x.ranking[r].distance, y.ranking[r].distance) << method;
            }
        }
        ByteWriter a;
        with.SaveCaches(a);
        ByteWriter b;
        without.SaveCaches(b);
        EXPECT_EQ(a.bytes(), b.bytes()) << method;
    }
    AgentParams params;
    params.Set("esf_weight", "0.25");
    EXPECT_EQ(params.esf_weight, 0.25);
    EXPECT_TRUE(params.ReadsEsf());
    EXPECT_TRUE(params.Extraction().esf);
    EXPECT_FALSE(AgentParams().Extraction().esf);
    params.esf_weight = 0.0;
    params.method.method = "esf";
    EXPECT_TRUE(params.Extraction().esf);
    params.esf_weight = -1.0;
    EXPECT_THROW(params.Validate(), InvalidArgument);
    params.esf_weight = 0.0;
    params.Set("size_weight", "0.5");
    EXPECT_EQ(params.size_weight, 0.5);
    params.Set("size_weight", "-1");
    EXPECT_THROW(params.Validate(), InvalidArgument);
    params.Set("size_weight", "inf");
    EXPECT_THROW(params.Validate(), InvalidArgument);
    // A record written before esf_weight or size_weight existed reads as 0: the channel off.
    EXPECT_EQ(AgentParams::RecordBase().esf_weight, 0.0);
    EXPECT_EQ(AgentParams::RecordBase().size_weight, 0.0);
}

// The size channel: d = shape / s_shape + w_size |log r - log r_i| / s_size, s_size the median
// over ordered within-category pairs of both radii; a view without a radius (0) adds no term.
TEST_F(AgentTest, SizeChannelMatchesADirectComputation) {
    auto params = SmallParams("bow");
    params.size_weight = 0.5;
    Agent agent(params, pool_);
    std::vector<std::vector<features::ViewFeatures>> stored(2);
    for (int c = 0; c < 2; ++c) {
        for (int i = 0; i < 4; ++i) {
            stored[c].push_back(ToView(data_.View(c, kRows)));
            stored[c].back().radius = i == 1 ? 0.0f : 0.04f + 0.03f * static_cast<float>(c + i * i);
        }
        agent.Teach(c == 0 ? "a" : "b", stored[c]);
    }
    const auto& method = agent.method();
    auto log_ratio = [](float a, float b) {
        return std::abs(std::log(static_cast<double>(a)) - std::log(static_cast<double>(b)));
    };
    std::vector<double> shape_pairs, size_pairs;
    ForEachWithinCategoryPair(agent, [&](int c, int i, int j, double shape) {
        shape_pairs.push_back(shape);
        if (i != 1 && j != 1) {
            size_pairs.push_back(log_ratio(stored[c][i].radius, stored[c][j].radius));
        }
    });
    const double s_shape = Median(shape_pairs);
    const double s_size = Median(size_pairs);
    ASSERT_GT(s_size, 0.0);
    EXPECT_DOUBLE_EQ(agent.Scales().size, s_size);
    auto target = ToView(data_.View(0, kRows));
    target.radius = 0.09f;
    const auto result = agent.Recognize(target);
    const auto d = method.Distances(target);
    ExpectLeastOverInstances(result, 4, [&](int c, int i) {
        double value = d[c][i] / s_shape;
        if (i != 1) value += 0.5 * log_ratio(target.radius, stored[c][i].radius) / s_size;
        return value;
    });
    // A target without a radius is compared by shape alone.
    target.radius = 0.0f;
    const auto shape_only = agent.Recognize(target);
    ExpectLeastOverInstances(shape_only, 4, [&](int c, int i) { return d[c][i] / s_shape; });
    // A stored radius that is not a positive finite number is none: saved and restored as 0.
    auto odd = ToView(data_.View(1, kRows));
    odd.radius = std::numeric_limits<float>::quiet_NaN();
    agent.Teach("b", std::vector{odd});
    const SavedAgent saved = SaveForMemory(agent);
    EXPECT_TRUE(RestoreWithoutFeatures(saved, {4, 5}).has_value());
}

// The kept distances are decoded when a change first needs them: a corrupted value is then a
// FormatError naming the caches it was read from, not a wrong scale.
TEST_F(AgentTest, CorruptedKeptDistancesAreAFormatErrorAtTheFirstChange) {
    auto params = SmallParams("bow");
    params.colour_weight = 0.3;
    Agent agent(params, pool_);
    SyntheticCategories views(3, 4, 29);
    TeachThreeColoured(agent, views, 5, 7);
    SavedAgent saved = SaveForMemory(agent);
    // The first category's first sorted colour distance, made negative.
    ByteReader in(saved.caches, "caches");
    in.ExpectHeader("OEAC", 5);
    in.Get<std::uint64_t>();  // the channels: colour
    in.GetString();
    in.Get<std::uint8_t>();
    in.Get<double>();
    in.Get<double>();
    in.GetArray<double>();
    in.Get<std::uint32_t>();
    in.GetArray<std::int32_t>();
    in.SkipArray<double>();
    const std::size_t count_at = in.offset();
    ASSERT_GT(in.Get<std::uint64_t>(), 0u);
    const double negative = -1.0;
    std::memcpy(saved.caches.data() + count_at + sizeof(std::uint64_t), &negative,
                sizeof(negative));
    auto light = RestoreWithoutFeatures(saved, {3, 3, 3});
    ASSERT_TRUE(light.has_value());
    light->Teach("bowl", ColouredViews(views.Views(1, 1, kRows), 1, 5, 7));
    try {
        (void)light->Scales();
        FAIL() << "a corrupted distance was used";
    } catch (const FormatError& error) {
        EXPECT_NE(std::string(error.what()).find("caches: within-category distances of mug"),
                  std::string::npos)
            << error.what();
    }
}

// Each category's spread is the mean over its instances of the least combined distance (as
// Recognize combines them, with the agent's scales) to another instance of it, bit for bit: with
// every channel on (some views without a colour histogram or a radius), and with the unknown
// threshold alone (shape distances as they are).
TEST_F(AgentTest, SpreadsAreTheMeanLeastCombinedDistanceBitForBit) {
    for (const bool channels : {true, false}) {
        SCOPED_TRACE(channels ? "every channel" : "unknown threshold alone");
        auto params = SmallParams("bow");
        params.unknown_threshold = 2.0;
        if (channels) {
            params.colour_weight = 0.3;
            params.esf_weight = 0.2;
            params.size_weight = 0.5;
        }
        Agent agent(params, pool_);
        Rng rng(17);
        std::vector<std::vector<features::ViewFeatures>> stored(2);
        for (int c = 0; c < 2; ++c) {
            for (int i = 0; i < 7; ++i) {
                Vector colour;
                if (i != 3) {
                    colour.resize(6);
                    for (auto& v : colour) v = 0.05f + static_cast<float>(rng.Uniform());
                    colour /= colour.sum();
                }
                stored[c].push_back(ToView(data_.View(c, kRows), colour));
                stored[c].back().radius =
                    i == 5 ? 0.0f : 0.02f + 0.1f * static_cast<float>(rng.Uniform());
            }
            agent.Teach(c == 0 ? "a" : "b", stored[c]);
        }
        const auto scales = agent.Scales();
        std::vector<std::vector<double>> least(2, std::vector<double>(7, INFINITY));
        ForEachWithinCategoryPair(agent, [&](int c, int i, int j, double shape) {
            const auto& a = stored[c][i];
            const auto& b = stored[c][j];
            double d = shape;
            if (channels) {
                d = d / scales.shape;
                if (a.colour.size() > 0 && b.colour.size() > 0) {
                    d += 0.3 *
                         representation::ChiSquared({a.colour.data(), 6}, {b.colour.data(), 6}) /
                         scales.colour;
                }
                const auto bins = static_cast<std::size_t>(a.esf.size());
                d += 0.2 * representation::ChiSquared({a.esf.data(), bins}, {b.esf.data(), bins}) /
                     scales.esf;
                if (a.radius > 0.0f && b.radius > 0.0f) {
                    d += 0.5 *
                         std::abs(std::log(static_cast<double>(a.radius)) -
                                  std::log(static_cast<double>(b.radius))) /
                         scales.size;
                }
            }
            least[c][i] = std::min(least[c][i], d);
        });
        for (int c = 0; c < 2; ++c) {
            double sum = 0.0;
            for (const double value : least[c]) sum += value;
            EXPECT_EQ(scales.category_spread[c], sum / 7.0) << c;
        }
    }
}

// The ESF and size channels survive Save/Load and LoadWithoutFeatures exactly.
TEST_F(AgentTest, EsfAndSizeChannelsRoundTripExactly) {
    auto params = SmallParams("hybrid");
    params.esf_weight = 0.4;
    params.colour_weight = 0.1;
    params.size_weight = 0.3;
    Agent agent = Taught(params);
    const SavedAgent saved = SaveForMemory(agent);
    std::vector<std::vector<features::ViewFeatures>> views(3);
    std::vector<int> counts;
    for (int c = 0; c < 3; ++c) {
        for (int i = 0; i < agent.method().NumInstances(c); ++i) {
            views[c].push_back(agent.method().Instance(c, i));
        }
        counts.push_back(agent.method().NumInstances(c));
    }
    ByteReader in(saved.state, "state");
    Agent loaded = Agent::Load(in, views);
    EXPECT_TRUE(in.AtEnd());
    auto light = RestoreWithoutFeatures(saved, counts);
    ASSERT_TRUE(light.has_value());
    EXPECT_EQ(light->Scales().size, agent.Scales().size);
    EXPECT_NE(agent.Scales().size, 1.0);  // learned from the stored radii
    for (int c = 0; c < 3; ++c) {
        const auto target = ToView(data_.View(c, kRows));
        const auto x = agent.Recognize(target);
        const auto y = loaded.Recognize(target);
        const auto z = light->Recognize(target);
        for (std::size_t r = 0; r < x.ranking.size(); ++r) {
            EXPECT_EQ(x.ranking[r].distance, y.ranking[r].distance);
            EXPECT_EQ(x.ranking[r].distance, z.ranking[r].distance);
        }
    }
}

// Every method rejects every parameter it ignores, naming the methods that read it, and
// accepts every parameter it reads.
TEST(AgentParamsTest, EveryMethodRejectsEveryParameterItIgnores) {
    int rejected = 0;
    for (const auto& method : representation::MethodNames()) {
        AgentParams params;
        params.method.method = method;
        for (const auto& [field, value] : params.Fields()) {
            const std::vector<std::string> given = {field};
            if (field == "esf_samples" || field == "esf_seed" || field == "colour_space" ||
                field == "colour_bins") {
                // Read only when their channel is on (checked below).
                continue;
            }
            if (AgentParams::UsesParameter(method, field)) {
                EXPECT_NO_THROW(params.RejectIgnored(given)) << method << " " << field;
                continue;
            }
            ++rejected;
            try {
                params.RejectIgnored(given);
                ADD_FAILURE() << method << " accepted " << field;
            } catch (const InvalidArgument& error) {
                const std::string message = error.what();
                EXPECT_NE(message.find(field), std::string::npos) << message;
                EXPECT_NE(message.find("not used by method " + method), std::string::npos)
                    << message;
                for (const auto& user : representation::MethodsUsing(field)) {
                    EXPECT_NE(message.find(user), std::string::npos) << message;
                }
            }
        }
        // The feature and agent fields are read by every method.
        for (const char* field : {"voxel_size", "image_width", "k", "colour_weight"}) {
            EXPECT_TRUE(AgentParams::UsesParameter(method, field)) << method << " " << field;
        }
    }
    EXPECT_GT(rejected, 30);
    AgentParams bow;
    bow.method.method = "bow";
    const std::vector<std::string> neighbours = {"k", "specific_neighbours"};
    try {
        bow.RejectIgnored(neighbours);
        ADD_FAILURE() << "bow accepted specific_neighbours";
    } catch (const InvalidArgument& error) {
        EXPECT_STREQ(error.what(),
                     "agent parameter specific_neighbours: not used by method bow (used by "
                     "local-lda, hybrid)");
    }
    // The channels' own settings, only with their channel on.
    const std::vector<std::string> esf_fields = {"esf_samples", "esf_seed"};
    const std::vector<std::string> colour_fields = {"colour_space", "colour_bins"};
    EXPECT_THROW(bow.RejectIgnored(esf_fields), InvalidArgument);
    EXPECT_THROW(bow.RejectIgnored(colour_fields), InvalidArgument);
    bow.esf_weight = 0.5;
    bow.colour_weight = 0.2;
    EXPECT_NO_THROW(bow.RejectIgnored(esf_fields));
    EXPECT_NO_THROW(bow.RejectIgnored(colour_fields));
    AgentParams esf;
    esf.method.method = "esf";
    EXPECT_NO_THROW(esf.RejectIgnored(esf_fields));
    EXPECT_THROW(AgentParams::UsesParameter("svm", "k"), InvalidArgument);
    EXPECT_THROW(AgentParams::UsesParameter("bow", "no_such_field"), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::learning

namespace oe3d::learning {
namespace {

TEST(AgentExtraction, SeveralAgentsExtractEsfWhenAnyReadsIt) {
    AgentParams bow;
    bow.method.method = "bow";
    AgentParams esf;
    esf.method.method = "esf";
    const std::vector<AgentParams> both = {bow, esf};
    EXPECT_FALSE(Extraction(std::span<const AgentParams>(both.data(), 1)).esf);
    EXPECT_TRUE(Extraction(both).esf);
    EXPECT_EQ(Extraction(both).Key(), esf.Extraction().Key());
    EXPECT_THROW(Extraction(std::span<const AgentParams>()), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::learning
