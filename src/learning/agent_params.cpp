// AgentParams (agent.h): the agent's own fields in one table, beside the features' and the
// method's, which keep their own (FeatureParams, MethodParams). A channel's weight is a row
// of the table that names its channel: the rows' order is the channels' (channel.h).
#include <algorithm>
#include <cmath>
#include <string>

#include "channel.h"
#include "core/param_table.h"
#include "oe3d/core/error.h"
#include "oe3d/learning/agent.h"
#include "oe3d/representation/method.h"

namespace oe3d::learning {
namespace {

using A = AgentParams;
using oe3d::detail::AtLeast;
using oe3d::detail::Number;
using oe3d::detail::ParamTable;
using oe3d::detail::Rule;

const Rule<double> kWeight = {[](double v) { return v >= 0.0 && std::isfinite(v); },
                              "must be a finite number >= 0"};

using Row = oe3d::detail::Param<AgentParams, const detail::Channel*>;

// The row of a channel's weight ("<name>_weight").
Row Weight(const detail::Channel& channel) {
    return Number(std::string(channel.name) + "_weight", channel.weight, kWeight, &channel);
}

// The agent's own fields, in the order Fields() records them (after the features' and the
// method's).
const ParamTable<AgentParams, const detail::Channel*>& Table() {
    static const ParamTable<AgentParams, const detail::Channel*> table(
        "agent parameter",
        {
            Number<A, int, const detail::Channel*>("k", &A::k, AtLeast(1, "must be >= 1")),
            Weight(detail::kColourChannel),
            Number<A, double, const detail::Channel*>("unknown_threshold", &A::unknown_threshold,
                                                      {kWeight.holds, kWeight.must + " (0 = off)"}),
            Weight(detail::kEsfChannel),
            Weight(detail::kSizeChannel),
        });
    return table;
}

bool IsFeatureField(std::string_view field) {
    for (const auto& [name, value] : features::FeatureParams().Fields()) {
        if (name == field) return true;
    }
    return false;
}

bool IsMethodField(std::string_view field) {
    for (const auto& [name, value] : representation::MethodParams().Fields()) {
        if (name == field) return true;
    }
    return false;
}

[[noreturn]] void Bad(std::string_view field, const std::string& problem) {
    throw InvalidArgument(Table().What(field) + ": " + problem);
}

}  // namespace

void AgentParams::Validate() const {
    features.Validate();
    method.Validate();
    Table().Validate(*this);
}

std::vector<std::pair<std::string, std::string>> AgentParams::Fields() const {
    // The feature fields are FeatureParams' own (the same names and text forms).
    std::vector<std::pair<std::string, std::string>> fields = features.Fields();
    // "threads" is the method's and also sets the features' (Set keeps them equal).
    for (auto& field : method.Fields()) fields.push_back(std::move(field));
    for (auto& field : Table().Fields(*this)) fields.push_back(std::move(field));
    return fields;
}

void AgentParams::Set(std::string_view name, std::string_view value) {
    if (features.Set(name, value) || Table().Set(*this, name, value)) return;
    method.Set(name, value);
    if (name == "threads") features.threads = method.threads;
}

AgentParams AgentParams::RecordBase() {
    AgentParams params;
    params.method = representation::MethodParams::RecordBase();
    return params;
}

bool AgentParams::ReadsEsf() const {
    const auto on = detail::ChannelsOn(*this);
    return representation::ReadsEsf(method.method) ||
           std::any_of(on.begin(), on.end(),
                       [](const auto* channel) { return channel->reads_esf; });
}

features::FeatureParams AgentParams::Extraction() const {
    features::FeatureParams extraction = features;
    extraction.esf = extraction.esf || ReadsEsf();
    return extraction;
}

features::FeatureParams Extraction(std::span<const AgentParams> params) {
    if (params.empty()) throw InvalidArgument("feature extraction: no agent parameters");
    features::FeatureParams extraction = params.front().Extraction();
    for (const auto& p : params) extraction.esf = extraction.esf || p.ReadsEsf();
    return extraction;
}

bool AgentParams::UsesParameter(std::string_view method, std::string_view field) {
    if (IsMethodField(field)) return representation::UsesParameter(method, field);
    (void)representation::NeedsPool(method);  // InvalidArgument for an unknown method
    if (IsFeatureField(field) || Table().Find(field) != nullptr) return true;
    Bad(field, "no such parameter");
}

void AgentParams::RejectIgnored(std::span<const std::string> given) const {
    for (const auto& field : given) {
        // The ESF extraction's settings are read when something reads ESF.
        if ((field == "esf_samples" || field == "esf_seed") && !ReadsEsf() && !features.esf) {
            Bad(field, "not used: nothing reads ESF (method esf, or esf_weight > 0, does)");
        }
        // A channel's own settings are read only when it is on.
        for (const detail::Channel* channel : detail::Channels()) {
            const auto& own = channel->feature_fields;
            if (this->*(channel->weight) > 0.0 ||
                std::find(own.begin(), own.end(), field) == own.end()) {
                continue;
            }
            const std::string weight = std::string(channel->name) + "_weight";
            Bad(field, "not used: " + weight + " is 0 (the " + std::string(channel->name) +
                           " channel is off)");
        }
        if (UsesParameter(method.method, field)) continue;
        std::string users;
        for (const auto& name : representation::MethodsUsing(field)) {
            users += (users.empty() ? "" : ", ") + name;
        }
        Bad(field, "not used by method " + method.method + " (used by " + users + ")");
    }
}

namespace detail {

std::span<const Channel* const> Channels() {
    static const std::vector<const Channel*> channels = [] {
        std::vector<const Channel*> rows;
        for (const auto& row : Table().rows()) {
            if (row.meta != nullptr) rows.push_back(row.meta);
        }
        return rows;
    }();
    return channels;
}

}  // namespace detail

}  // namespace oe3d::learning
