#include "oe3d/learning/presets.h"

#include "oe3d/core/error.h"

namespace oe3d::learning {

std::span<const Preset> Presets() {
    static const std::vector<Preset> presets = {
        {"paper", "the paper's Hybrid at its settings: the defaults", {{"method", "hybrid"}}},
        {"recommended",
         "BoW + ESF + HSV colour + size, chosen on restaurant20 with objects held out: "
         "docs/results.md section 8",
         {{"method", "bow"},
          // Implied by esf_weight > 0 (AgentParams::Extraction); stated so that a memory's and
          // a result's parameters say what is extracted.
          {"esf", "true"},
          {"esf_weight", "1"},
          {"esf_samples", "5000"},
          {"colour_weight", "0.2"},
          {"colour_space", "hsv"},
          {"colour_bins", "8x4x4"},
          {"size_weight", "0.25"}}},
        {"lifetime",
         "the paper's Hybrid with the bag of shared words as its shared half, so that a teach "
         "reads and rewrites only its own category (docs/memory.md): objects held out 0.729 "
         "against the paper's 0.724, docs/results.md section 10",
         {{"method", "hybrid"}, {"bow_shared_half", "true"}, {"dictionary_update", "bounded"}}},
        {"fast",
         "the paper's Hybrid with 10 Lloyd iterations per dictionary, 10 Gibbs sweeps per new "
         "object and 400 rejuvenated tokens: the same accuracy within the seed noise at about "
         "half the time, for sweeps and quick studies (objects held out, seeds 1-5: 0.728 "
         "against 0.728; docs/results.md section 11)",
         {{"method", "hybrid"},
          {"kmeans_iterations", "10"},
          {"gibbs_iterations", "10"},
          {"rejuvenation_tokens", "400"}}},
    };
    return presets;
}

const Preset& FindPreset(std::string_view name) {
    std::string known;
    for (const auto& preset : Presets()) {
        if (preset.name == name) return preset;
        known += (known.empty() ? "" : ", ") + preset.name;
    }
    throw InvalidArgument("unknown preset '" + std::string(name) + "' (known: " + known + ")");
}

AgentParams ApplyPreset(std::string_view name, AgentParams base) {
    for (const auto& [field, value] : FindPreset(name).fields) base.Set(field, value);
    base.Validate();
    return base;
}

std::vector<std::string> PresetFields(std::string_view name) {
    std::vector<std::string> fields;
    for (const auto& [field, value] : FindPreset(name).fields) fields.push_back(field);
    return fields;
}

}  // namespace oe3d::learning
