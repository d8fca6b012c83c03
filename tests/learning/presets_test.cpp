// Presets (learning/presets.h): every preset names real fields with valid values, applying one
// sets exactly its fields over any base, and an unknown name is an error naming the known ones.
#include "oe3d/learning/presets.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "oe3d/core/error.h"

namespace oe3d::learning {
namespace {

std::map<std::string, std::string> FieldMap(const AgentParams& params) {
    std::map<std::string, std::string> fields;
    for (const auto& [name, value] : params.Fields()) fields[name] = value;
    return fields;
}

TEST(Presets, EveryPresetSetsKnownFieldsToValidValues) {
    ASSERT_GE(Presets().size(), 2u);
    std::set<std::string> names;
    const auto known = FieldMap(AgentParams{});
    for (const auto& preset : Presets()) {
        EXPECT_TRUE(names.insert(preset.name).second) << "two presets named " << preset.name;
        EXPECT_FALSE(preset.description.empty()) << preset.name;
        for (const auto& [field, value] : preset.fields) {
            EXPECT_TRUE(known.count(field) > 0) << preset.name << ": unknown field " << field;
        }
        const AgentParams params = ApplyPreset(preset.name, AgentParams{});
        EXPECT_NO_THROW(params.Validate()) << preset.name;
        // A preset is consistent: it sets no field its own method ignores.
        EXPECT_NO_THROW(params.RejectIgnored(PresetFields(preset.name))) << preset.name;
    }
}

TEST(Presets, ApplyingSetsExactlyThePresetsFieldsOverTheBase) {
    AgentParams base;
    base.method.shared_words = 37;  // a field no preset sets: kept
    base.k = 3;
    for (const auto& preset : Presets()) {
        const auto before = FieldMap(base);
        const auto after = FieldMap(ApplyPreset(preset.name, base));
        std::map<std::string, std::string> set(preset.fields.begin(), preset.fields.end());
        for (const auto& [name, value] : before) {
            const auto it = set.find(name);
            if (it == set.end()) {
                EXPECT_EQ(after.at(name), value) << preset.name << " changed " << name;
            } else {
                // Fields() prints the value in its canonical text form: compare by re-setting.
                AgentParams expected = base;
                expected.Set(name, it->second);
                EXPECT_EQ(after.at(name), FieldMap(expected).at(name)) << preset.name << name;
            }
        }
    }
}

TEST(Presets, TheRecommendedConfigurationIsBowWithTheEsfColourAndSizeChannels) {
    const AgentParams params = ApplyPreset("recommended", AgentParams{});
    EXPECT_EQ(params.method.method, "bow");
    EXPECT_GT(params.esf_weight, 0.0);
    EXPECT_GT(params.colour_weight, 0.0);
    EXPECT_GT(params.size_weight, 0.0);
    EXPECT_TRUE(params.ReadsEsf());
    EXPECT_TRUE(params.Extraction().esf);
    // A memory made with the preset records that ESF is extracted.
    EXPECT_TRUE(params.features.esf);
    EXPECT_EQ(FieldMap(params).at("esf"), "true");
    // The paper's preset is the defaults.
    EXPECT_EQ(FieldMap(ApplyPreset("paper", AgentParams{})), FieldMap(AgentParams{}));
}

TEST(Presets, TheFastPresetIsThePapersHybridWithFewerIterations) {
    const auto paper = FieldMap(AgentParams{});
    const auto fast = FieldMap(ApplyPreset("fast", AgentParams{}));
    const std::map<std::string, std::string> changed = {
        {"kmeans_iterations", "10"}, {"gibbs_iterations", "10"}, {"rejuvenation_tokens", "400"}};
    for (const auto& [name, value] : paper) {
        const auto it = changed.find(name);
        EXPECT_EQ(fast.at(name), it == changed.end() ? value : it->second) << name;
    }
}

TEST(Presets, AnUnknownNameIsAnErrorNamingTheKnownPresets) {
    try {
        FindPreset("recomended");
        FAIL() << "no error";
    } catch (const InvalidArgument& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("recomended"), std::string::npos) << what;
        for (const auto& preset : Presets()) {
            EXPECT_NE(what.find(preset.name), std::string::npos) << what;
        }
    }
    EXPECT_THROW(ApplyPreset("", AgentParams{}), InvalidArgument);
    EXPECT_THROW(PresetFields("none"), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::learning
