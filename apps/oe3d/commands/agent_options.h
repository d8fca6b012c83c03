// The agent's parameters as command-line options, made in one place for every command that
// takes them (init, evaluate, scene teach --create, features): one option per field of
// learning::AgentParams::Fields(), spelled --<field with '_' as '-'> (support_angle_cos ->
// --support-angle-cos), its help "agent parameter <field> (default <value>)", its value the
// field's text form (AgentParams::Set). The result JSON, the memory's info and the library use
// the field names themselves. With Fields::kAll there is also --preset NAME
// (learning/presets.h): the preset's fields are set first, then the options given explicitly.
#pragma once

#include <CLI/CLI.hpp>

#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "oe3d/learning/agent.h"

namespace oe3d::cli {

// "support_angle_cos" -> "--support-angle-cos".
std::string OptionName(std::string_view field);

// The fields of features::FeatureParams::Fields() (voxel_size, ..., esf_seed, colour_bins).
bool IsFeatureField(std::string_view field);

class AgentOptions {
  public:
    enum class Fields { kAll, kFeatures };
    // Adds one option per field (all, or only the feature fields), except the fields in
    // `skip`, which the command spells itself with a meaning of its own (e.g. evaluate's
    // --seed seeds the folds and pools too; its --threads runs folds in parallel); with
    // Fields::kAll also --preset NAME, its help listing every preset.
    void Add(CLI::App& app, Fields fields = Fields::kAll, const std::set<std::string>& skip = {});
    // `base` with the preset's fields (when --preset was given; InvalidArgument for an unknown
    // name), then every option given on the command line applied (InvalidArgument if bad).
    // A preset's field the command skipped (e.g. evaluate's method) is set too: the command
    // overrides it only when its own option was given (see PresetMethod).
    learning::AgentParams Apply(learning::AgentParams base) const;
    learning::AgentParams Params() const { return Apply(learning::AgentParams{}); }
    // The fields given on the command line, in field order (not the preset's: a preset is
    // consistent by construction, and its channels apply to any method).
    std::vector<std::string> Given() const;
    bool Empty() const { return values_.empty() && preset_.empty(); }
    // The --preset name ("" when none).
    const std::string& preset() const { return preset_; }
    // The preset's method, or `fallback` when no preset was given or it sets no method.
    std::string PresetMethod(const std::string& fallback) const;

  private:
    std::string preset_;
    std::vector<std::string> order_;             // field names in Fields() order
    std::map<std::string, std::string> values_;  // field name -> text given
};

}  // namespace oe3d::cli
