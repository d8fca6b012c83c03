#include "agent_options.h"

#include <algorithm>

#include "oe3d/learning/presets.h"

namespace oe3d::cli {

std::string OptionName(std::string_view field) {
    std::string name = "--";
    for (const char c : field) name += c == '_' ? '-' : c;
    return name;
}

bool IsFeatureField(std::string_view field) {
    static const std::set<std::string> names = [] {
        std::set<std::string> fields;
        for (const auto& [name, value] : features::FeatureParams{}.Fields()) fields.insert(name);
        return fields;
    }();
    return names.count(std::string(field)) > 0;
}

void AgentOptions::Add(CLI::App& app, Fields fields, const std::set<std::string>& skip) {
    const learning::AgentParams defaults;
    for (const auto& [name, value] : defaults.Fields()) {
        if (skip.count(name) > 0) continue;
        if (fields == Fields::kFeatures && !IsFeatureField(name)) continue;
        order_.push_back(name);
        const std::string field = name;
        app.add_option_function<std::string>(
               OptionName(name), [this, field](const std::string& text) { values_[field] = text; },
               "agent parameter " + field + " (default " + value + ")")
            ->type_name("VALUE")
            ->group("Agent parameters");
    }
    if (fields != Fields::kAll) return;
    // One line (the help parsers of tests/apps/cli_vocabulary.py read one line per option).
    std::string help = "a named set of agent parameters, set before the options given here:";
    for (const auto& preset : learning::Presets()) {
        help += " " + preset.name + " =";
        for (const auto& [field, value] : preset.fields)
            help += " " + OptionName(field) + " " + value;
        help += " (" + preset.description + ");";
    }
    help.back() = '.';
    app.add_option("--preset", preset_, help)->type_name("NAME")->group("Agent parameters");
}

learning::AgentParams AgentOptions::Apply(learning::AgentParams base) const {
    if (!preset_.empty()) base = learning::ApplyPreset(preset_, std::move(base));
    // In field order, so that `threads` (which also sets the features' threads) and any field
    // that depends on another apply the same way whatever the command line's order.
    for (const auto& name : order_) {
        const auto it = values_.find(name);
        if (it != values_.end()) base.Set(name, it->second);
    }
    return base;
}

std::string AgentOptions::PresetMethod(const std::string& fallback) const {
    if (preset_.empty()) return fallback;
    for (const auto& [field, value] : learning::FindPreset(preset_).fields) {
        if (field == "method") return value;
    }
    return fallback;
}

std::vector<std::string> AgentOptions::Given() const {
    std::vector<std::string> given;
    for (const auto& name : order_) {
        if (values_.count(name) > 0) given.push_back(name);
    }
    return given;
}

}  // namespace oe3d::cli
