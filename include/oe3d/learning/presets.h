// Presets: named sets of agent parameters a user can ask for by name (`--preset NAME` on every
// command that takes agent parameters), instead of spelling each field.
//
// A preset is a list of (field, text value) pairs over the names of AgentParams::Fields(),
// applied with AgentParams::Set onto a base; the fields a preset leaves out keep the base's
// values, and options given explicitly on the command line are applied after the preset, so
// they win. A preset is only a way to write parameters: a memory created with one stores the
// resulting fields like any others (a later change of the preset does not change it), and a
// result file records the fields and the preset's name.
//
//   paper        the paper's method at the paper's settings: hybrid, AgentParams{} defaults
//   recommended  the configuration chosen for restaurant20 with whole objects held out
//                (issue 12; docs/results.md section 8): BoW on spin images + the ESF
//                channel (weight 1, 5,000 triplets) + an HSV 8x4x4 colour channel (weight 0.2)
//
// Threading: the table is immutable; every function may be called from any thread.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "oe3d/learning/agent.h"

namespace oe3d::learning {

struct Preset {
    std::string name;
    std::string description;  // one line, for the command line's help
    // (field of AgentParams::Fields(), text value), applied in this order.
    std::vector<std::pair<std::string, std::string>> fields;
};

// Every preset, in the order the help lists them.
std::span<const Preset> Presets();
// The preset of this name; InvalidArgument naming the known presets for any other name.
const Preset& FindPreset(std::string_view name);
// `base` with the preset's fields set (AgentParams::Set), then validated.
AgentParams ApplyPreset(std::string_view name, AgentParams base);
// The names of the fields the preset sets.
std::vector<std::string> PresetFields(std::string_view name);

}  // namespace oe3d::learning
