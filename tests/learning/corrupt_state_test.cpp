// Regressions of the agent decoders (fuzz/agent_load_fuzz.cpp, agent_caches_fuzz.cpp): each
// corrupted state or caches blob below was accepted, or crashed, or allocated gigabytes, before
// its fix; it must now be a FormatError when it is read.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "../representation/synthetic_data.h"
#include "oe3d/core/bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/learning/agent.h"
#include "oe3d/topics/lda.h"

namespace oe3d::learning {
namespace {

using oe3d::testing::SyntheticCategories;

AgentParams Small(const std::string& method, int shared_words) {
    AgentParams params;
    params.features.image_width = 4;  // 45 bins, as the synthetic data
    params.method.method = method;
    params.method.shared_words = shared_words;
    params.method.topics = 4;
    params.method.specific_words = 5;
    params.method.gibbs_iterations = 5;
    params.method.kmeans_iterations = 10;
    return params;
}

// Two categories ("mug", "bowl") of two views of synthetic spin images; edit(view, c, i) sets
// what a test needs on view i of category c.
template <typename Edit>
Agent TaughtEdited(const AgentParams& params, Edit edit) {
    SyntheticCategories data(2, 3, 5);
    Agent agent(params, data.Pool(4, 12));
    for (int c = 0; c < 2; ++c) {
        std::vector<features::ViewFeatures> views(2);
        for (int i = 0; i < 2; ++i) {
            views[i].spin_images = data.View(c, 12);
            edit(views[i], c, i);
        }
        agent.Teach(c == 0 ? "mug" : "bowl", views);
    }
    return agent;
}

// The first view of each category has `colour` as its colour histogram.
Agent Taught(const AgentParams& params, const Vector& colour) {
    return TaughtEdited(params, [&](features::ViewFeatures& view, int, int i) {
        if (i == 0) view.colour = colour;
    });
}

std::vector<std::vector<features::ViewFeatures>> NoSpinImages(const Agent& agent) {
    std::vector<std::vector<features::ViewFeatures>> views;
    for (const auto& name : agent.Categories()) {
        const int c = static_cast<int>(views.size());
        views.emplace_back(agent.InstanceCount(name));
        for (int i = 0; i < agent.InstanceCount(name); ++i) {
            views.back()[i].spin_images = agent.method().Instance(c, i).spin_images;
        }
    }
    return views;
}

std::vector<int> Counts(const Agent& agent) {
    std::vector<int> counts;
    for (const auto& name : agent.Categories()) counts.push_back(agent.InstanceCount(name));
    return counts;
}

// A colour bin far outside [0, 1] (finite) was accepted, and its chi-squared overflowed to
// inf / inf: every recognition ranked a category at NaN (found by both fuzz targets).
TEST(CorruptStateTest, ColourOutsideTheUnitRangeIsRefused) {
    AgentParams params = Small("bow", 6);
    params.colour_weight = 0.2;
    Vector colour = Vector::Constant(72, 1.0f / 72);
    colour[3] = 3e38f;
    const Agent agent = Taught(params, colour);
    ByteWriter state;
    ByteWriter caches;
    agent.Save(state);
    agent.SaveCaches(caches);

    ByteReader in(state.bytes(), "state");
    EXPECT_THROW(Agent::Load(in, NoSpinImages(agent)), FormatError);
    ByteReader state_in(state.bytes(), "state");
    ByteReader caches_in(caches.bytes(), "caches");
    EXPECT_THROW(Agent::LoadWithoutFeatures(state_in, caches_in, Counts(agent)), FormatError);
}

// Caches of a method with other parameters (here 5 shared words for a state of 6) were accepted:
// their stored histograms are shorter than the target's, and the distance read past them.
TEST(CorruptStateTest, CachedRepresentationsOfAnotherSizeAreRefused) {
    const Vector no_colour;
    const Agent six = Taught(Small("bow", 6), no_colour);
    const Agent five = Taught(Small("bow", 5), no_colour);
    ByteWriter state;
    ByteWriter caches;
    six.Save(state);
    five.SaveCaches(caches);
    ByteReader state_in(state.bytes(), "state");
    ByteReader caches_in(caches.bytes(), "caches");
    EXPECT_THROW(Agent::LoadWithoutFeatures(state_in, caches_in, Counts(six)), FormatError);
}

// A local-lda state whose topic models run other Gibbs iterations than its params say was
// accepted, and each target's inference ran the models' own count: 2^31 sweeps from a
// corrupted count hung recognition (found by both fuzz targets).
TEST(CorruptStateTest, TopicModelsOfOtherIterationsAreRefused) {
    AgentParams params = Small("local-lda", 6);
    params.method.gibbs_iterations = 20;
    const Agent agent = Taught(params, Vector());
    ByteWriter state;
    agent.Save(state);
    // The params record says 10 iterations, the models still 20.
    std::vector<std::uint8_t> bytes = state.bytes();
    const std::string field = "gibbs_iterations";
    auto at = std::search(bytes.begin(), bytes.end(), field.begin(), field.end());
    ASSERT_NE(at, bytes.end());
    at += static_cast<std::ptrdiff_t>(field.size() + sizeof(std::uint64_t));
    ASSERT_EQ(std::string(at, at + 2), "20");
    *at = '1';
    ByteReader in(bytes, "state");
    EXPECT_THROW(Agent::Load(in, NoSpinImages(agent)), FormatError);
}

// A state whose params ask for 100000 words x 10000 topics: the empty method built before
// anything else was read allocated the topic model's 4 GB of counts.
TEST(CorruptStateTest, HugeTopicModelParamsAllocateNothing) {
    AgentParams params = Small("lda", 6);
    params.method.shared_words = 100000;
    params.method.topics = 10000;
    ByteWriter out;
    out.Header("OEAG", 1);
    const auto fields = params.Fields();
    out.Put<std::uint64_t>(fields.size());
    for (const auto& [name, value] : fields) {
        out.PutString(name);
        out.PutString(value);
    }
    out.Put<std::uint64_t>(0);  // categories
    ByteReader in(out.bytes(), "state");
    EXPECT_THROW(Agent::Load(in, {}), FormatError);
}

// An LDA header claiming 10^6 words x 10^4 topics (valid each) allocated 40 GB of counts.
TEST(CorruptStateTest, HugeLdaIsRefusedBeforeItsCountsAreAllocated) {
    ByteWriter out;
    out.Header("OELD", 1);
    out.Put<std::int32_t>(1000000);  // words
    out.Put<std::int32_t>(10000);    // topics
    out.Put<double>(1.0);            // alpha
    out.Put<double>(0.1);            // beta
    out.Put<std::int32_t>(10);       // gibbs iterations
    out.Put<std::int32_t>(0);        // rejuvenation tokens
    out.Put<std::uint64_t>(1);       // seed
    ByteReader in(out.bytes(), "lda");
    EXPECT_THROW(topics::Lda::Load(in), FormatError);
}

// An LDA whose second document claims 2^63 - 3 tokens overflowed the running token count
// (UBSan, found by agent_caches_fuzz) instead of being refused as more tokens than stored.
TEST(CorruptStateTest, LdaDocumentLengthsCannotOverflow) {
    topics::LdaParams params;
    params.words = 4;
    params.topics = 2;
    topics::Lda lda(params);
    lda.AddDocument(std::vector<int>{0, 1, 2, 3});
    lda.AddDocument(std::vector<int>{1});
    ByteWriter out;
    lda.Save(out);
    // The lengths array (after the ids array of the two documents) is {4, 1}: make it
    // {4, 2^63 - 3}.
    std::vector<std::uint8_t> bytes = out.bytes();
    const std::int64_t lengths[] = {4, 1};
    auto at =
        std::search(bytes.begin(), bytes.end(), reinterpret_cast<const std::uint8_t*>(lengths),
                    reinterpret_cast<const std::uint8_t*>(lengths) + sizeof(lengths));
    ASSERT_NE(at, bytes.end());
    const std::int64_t huge = std::numeric_limits<std::int64_t>::max() - 2;
    std::memcpy(&*at + sizeof(std::int64_t), &huge, sizeof(huge));
    ByteReader in(bytes, "lda");
    EXPECT_THROW(topics::Lda::Load(in), FormatError);
}

// An empty matrix claiming 2^63 columns was returned with a negative column count, one of 2^31
// columns hung the caches' finiteness check over none (found by agent_caches_fuzz), and an
// empty array was copied through a null pointer (UBSan, the seeds of both fuzz targets).
TEST(CorruptStateTest, ByteReaderBoundsEveryDimension) {
    for (const std::uint64_t columns : {std::uint64_t{1} << 63, std::uint64_t{1} << 31}) {
        std::vector<std::uint8_t> bytes(2 * sizeof(std::uint64_t), 0);  // rows 0, then columns
        std::memcpy(bytes.data() + sizeof(std::uint64_t), &columns, sizeof(columns));
        ByteReader matrix(bytes, "matrix");
        EXPECT_THROW(matrix.GetMatrix(), FormatError) << columns;
    }

    // An empty float array, then a 0 x 3 matrix (PutArray and PutMatrix would write them so).
    std::vector<std::uint8_t> empty(3 * sizeof(std::uint64_t), 0);
    empty[2 * sizeof(std::uint64_t)] = 3;
    ByteReader in(empty, "empty");
    EXPECT_TRUE(in.GetArray<float>().empty());
    EXPECT_EQ(in.GetMatrix().cols(), 3);
    in.ExpectEnd();
}

// Every view with an ESF histogram (and a radius); the first view of each category's is `esf`.
Agent TaughtWithEsf(const AgentParams& params, const Vector& esf) {
    return TaughtEdited(params, [&](features::ViewFeatures& view, int, int i) {
        view = oe3d::testing::AsView(std::move(view.spin_images));
        if (i == 0) view.esf = esf;
    });
}

// The ESF channel's histograms are checked as the colour ones are, and caches written for
// another ESF channel setting (another layout) are refused.
TEST(CorruptStateTest, EsfOutsideTheUnitRangeAndCachesOfAnotherChannelAreRefused) {
    Vector esf = Vector::Constant(640, 1.0f / 640);
    AgentParams params = Small("bow", 6);
    params.esf_weight = 0.3;
    const Agent good = TaughtWithEsf(params, esf);
    esf[5] = 3e38f;
    const Agent bad = TaughtWithEsf(params, esf);
    ByteWriter state;
    ByteWriter caches;
    bad.Save(state);
    bad.SaveCaches(caches);
    ByteReader in(state.bytes(), "state");
    EXPECT_THROW(Agent::Load(in, NoSpinImages(bad)), FormatError);
    ByteReader state_in(state.bytes(), "state");
    ByteReader caches_in(caches.bytes(), "caches");
    EXPECT_THROW(Agent::LoadWithoutFeatures(state_in, caches_in, Counts(bad)), FormatError);

    AgentParams off = params;
    off.esf_weight = 0.0;
    const Agent without = TaughtWithEsf(off, Vector::Constant(640, 1.0f / 640));
    ByteWriter good_state;
    good.Save(good_state);
    ByteWriter other_caches;
    without.SaveCaches(other_caches);
    ByteReader good_in(good_state.bytes(), "state");
    ByteReader other_in(other_caches.bytes(), "caches");
    EXPECT_THROW(Agent::LoadWithoutFeatures(good_in, other_in, Counts(good)), FormatError);
}

// A stored radius (the size channel) must be a finite number >= 0: the agent keeps one that is
// not a positive finite number as 0, so any other value is a corrupt state. Caches written for
// another size channel setting (another layout) are refused.
TEST(CorruptStateTest, RadiiThatAreNegativeOrNanAndCachesOfAnotherSizeSettingAreRefused) {
    constexpr float kMarker = 0.0712345f;  // the first view's radius, found in the state's bytes
    auto taught = [](const AgentParams& params) {
        return TaughtEdited(params, [](features::ViewFeatures& view, int c, int i) {
            view.radius = c == 0 && i == 0 ? kMarker : 0.05f + 0.01f * float(c + i);
        });
    };
    AgentParams params = Small("bow", 6);
    params.size_weight = 0.25;
    const Agent agent = taught(params);
    ByteWriter state;
    agent.Save(state);
    ByteWriter caches;
    agent.SaveCaches(caches);
    std::uint8_t marker[sizeof(float)];
    std::memcpy(marker, &kMarker, sizeof marker);
    const auto at =
        std::search(state.bytes().begin(), state.bytes().end(), marker, marker + sizeof marker);
    ASSERT_NE(at, state.bytes().end());
    for (const float bad :
         {-1.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
        std::vector<std::uint8_t> corrupt = state.bytes();
        std::memcpy(corrupt.data() + (at - state.bytes().begin()), &bad, sizeof bad);
        ByteReader in(corrupt, "state");
        EXPECT_THROW(Agent::Load(in, NoSpinImages(agent)), FormatError) << bad;
        ByteReader state_in(corrupt, "state");
        ByteReader caches_in(caches.bytes(), "caches");
        EXPECT_THROW(Agent::LoadWithoutFeatures(state_in, caches_in, Counts(agent)), FormatError)
            << bad;
    }
    AgentParams off = params;
    off.size_weight = 0.0;
    ByteWriter other_caches;
    taught(off).SaveCaches(other_caches);
    ByteReader good_in(state.bytes(), "state");
    ByteReader other_in(other_caches.bytes(), "caches");
    EXPECT_THROW(Agent::LoadWithoutFeatures(good_in, other_in, Counts(agent)), FormatError);
}

// The esf method's cached histograms must be ESF histograms.
TEST(CorruptStateTest, EsfMethodCachesOfAnotherWidthAreRefused) {
    AgentParams params = Small("esf", 6);
    const Agent agent = TaughtWithEsf(params, Vector::Constant(640, 1.0f / 640));
    ByteWriter state;
    ByteWriter caches;
    agent.Save(state);
    agent.SaveCaches(caches);
    // The last histogram's length (a u64 before its 640 floats) made 639, one float dropped.
    constexpr std::size_t kLast = 640 * sizeof(float) + sizeof(std::uint64_t);
    ASSERT_GT(caches.bytes().size(), kLast);
    std::vector<std::uint8_t> cut(caches.bytes().begin(), caches.bytes().end() - sizeof(float));
    cut.at(cut.size() + sizeof(float) - kLast) = static_cast<std::uint8_t>(639 & 0xff);
    ByteReader state_in(state.bytes(), "state");
    ByteReader caches_in(cut, "caches");
    EXPECT_THROW(Agent::LoadWithoutFeatures(state_in, caches_in, Counts(agent)), FormatError);
    ByteReader good_state(state.bytes(), "state");
    ByteReader good_caches(caches.bytes(), "caches");
    EXPECT_TRUE(Agent::LoadWithoutFeatures(good_state, good_caches, Counts(agent)).has_value());
}

}  // namespace
}  // namespace oe3d::learning
