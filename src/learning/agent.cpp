#include "oe3d/learning/agent.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include "agent_probe.h"
#include "agent_state.h"
#include "oe3d/core/error.h"

namespace oe3d::learning {
namespace {

// Mean of the k least values (k capped at the count); +inf for no values.
double MeanOfLeast(std::vector<double> values, int k) {
    if (values.empty()) return std::numeric_limits<double>::infinity();
    const std::size_t n = std::min(values.size(), static_cast<std::size_t>(std::max(k, 1)));
    std::partial_sort(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n),
                      values.end());
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += values[i];
    return sum / static_cast<double>(n);
}

}  // namespace

void Agent::State::HoldChannels() {
    channels.clear();
    for (const detail::Channel* channel : detail::ChannelsOn(params)) {
        channels.push_back({channel, params.*(channel->weight), {}, {}});
    }
}

int Agent::State::Index(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

detail::ScaleInputs Agent::State::Inputs() const {
    return {*method, channels, names, params.method.seed};
}

void Agent::State::RequireFeatures(const char* change) const {
    if (!method->HasFeatures()) {
        throw representation::FeaturesNotAttached(
            std::string(change) +
            ": the agent was restored without its instances' features (AttachFeatures first)");
    }
}

std::vector<std::vector<double>> Agent::State::Combined(std::vector<std::vector<double>> shape,
                                                        const features::ViewFeatures& target,
                                                        const detail::Scales& s) const {
    if (!UsesChannels()) return shape;
    std::vector<Vector> of_target;
    for (const auto& held : channels) of_target.push_back(held.channel->value(target));
    for (std::size_t c = 0; c < shape.size(); ++c) {
        for (std::size_t i = 0; i < shape[c].size(); ++i) {
            double d = shape[c][i] / s.shape;
            for (std::size_t k = 0; k < channels.size(); ++k) {
                const auto& held = channels[k];
                if (const auto x = held.channel->distance(of_target[k], held.values[c][i])) {
                    d += held.weight * *x / s.channels[k];
                }
            }
            shape[c][i] = d;
        }
    }
    return shape;
}

const detail::Scales& Agent::State::CurrentScales() const {
    std::lock_guard guard(cache_lock);
    if (!dirty) return scales;
    scales = within.Compute(Inputs(), detail::kScalePairBudget, /*kept=*/true);
    dirty = false;
    return scales;
}

std::vector<int> Agent::State::FeaturesNeededToTeach(const std::string& category) const {
    const int index = Index(category);
    std::vector<int> needed =
        method->FeaturesNeededToAdd(index < 0 ? method->NumCategories() : index);
    if (NeedsScales() && method->PairDistancesNeedFeatures()) {
        needed.resize(method->NumCategories());
        std::iota(needed.begin(), needed.end(), 0);
    }
    return needed;
}

void Agent::State::Add(int category, std::span<const features::ViewFeatures> views) {
    method->AddInstances(category, views);
    for (auto& held : channels) {
        for (const auto& view : views) held.Add(category, view);
    }
    within.Changed(category, method->ChangesOnlyItsCategory());
    dirty = true;
}

void Agent::State::Remove(int category) {
    method->RemoveCategory(category);
    names.erase(names.begin() + category);
    for (auto& held : channels) held.Erase(category);
    within.Removed(category, method->ChangesOnlyItsCategory());
    dirty = true;
}

DistanceScales Agent::State::Public(const detail::Scales& s) const {
    DistanceScales out;
    out.shape = s.shape;
    for (std::size_t k = 0; k < channels.size(); ++k) {
        const std::string_view name = channels[k].channel->name;
        if (name == detail::kColourChannel.name) out.colour = s.channels[k];
        if (name == detail::kEsfChannel.name) out.esf = s.channels[k];
        if (name == detail::kSizeChannel.name) out.size = s.channels[k];
    }
    out.category_spread = s.category_spread;
    out.sampled = s.sampled;
    return out;
}

double NormalisedDistance(double distance, std::size_t category, std::span<const double> spreads) {
    double spread = spreads[category];
    if (!(spread > 0.0)) {
        // A single-instance category: the mean spread of the other categories.
        double sum = 0.0;
        int count = 0;
        for (double value : spreads) {
            if (value > 0.0) {
                sum += value;
                ++count;
            }
        }
        spread = count > 0 ? sum / count : 0.0;
    }
    return spread > 0.0 ? distance / spread : 0.0;
}

Agent::Agent(const AgentParams& params, const FeatureMatrix& pool)
    : state_(std::make_unique<State>()) {
    params.Validate();
    state_->params = params;
    state_->HoldChannels();
    state_->method = representation::CreateMethod(params.method, pool);
}

Agent::Agent(std::unique_ptr<State> state) : state_(std::move(state)) {}

Agent::~Agent() = default;
Agent::Agent(Agent&&) noexcept = default;
Agent& Agent::operator=(Agent&&) noexcept = default;

void Agent::Teach(const std::string& category, std::span<const features::ViewFeatures> views) {
    std::unique_lock guard(state_->lock);
    for (const int needed : state_->FeaturesNeededToTeach(category)) {
        if (!state_->method->HasFeatures(needed)) {
            throw representation::FeaturesNotAttached(
                "teach " + category + ": needs the features of category " + state_->names[needed] +
                ", and the agent was restored without them (AttachFeatures first)");
        }
    }
    if (category.empty() || category == kUnknown) {
        throw InvalidArgument("teach: '" + category + "' cannot be a category name");
    }
    if (views.empty()) throw InvalidArgument("teach " + category + ": no views");
    int index = state_->Index(category);
    if (index < 0) {
        state_->Add(state_->method->NumCategories(), views);
        state_->names.push_back(category);
    } else {
        state_->Add(index, views);
    }
}

Recognition Agent::Recognize(const features::ViewFeatures& view) const {
    std::shared_lock guard(state_->lock);
    const State& s = *state_;
    Recognition result;
    if (s.names.empty()) return result;
    static const detail::Scales kUnit;
    const detail::Scales& scales = s.NeedsScales() ? s.CurrentScales() : kUnit;
    const auto distances = s.Combined(s.method->Distances(view), view, scales);
    std::vector<double> ocd(distances.size());
    for (std::size_t c = 0; c < distances.size(); ++c) {
        ocd[c] = MeanOfLeast(distances[c], s.params.k);
    }
    std::vector<std::size_t> order(ocd.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return ocd[a] < ocd[b]; });
    for (std::size_t c : order) result.ranking.push_back({s.names[c], ocd[c]});
    result.category = result.ranking.front().category;
    result.distance = result.ranking.front().distance;
    if (s.params.unknown_threshold > 0.0 &&
        NormalisedDistance(result.distance, order.front(), scales.category_spread) >
            s.params.unknown_threshold) {
        result.category = kUnknown;
    }
    return result;
}

void Agent::Correct(const features::ViewFeatures& view, const std::string& true_category) {
    Teach(true_category, std::span<const features::ViewFeatures>(&view, 1));
}

void Agent::UpdateTopics() {
    std::unique_lock guard(state_->lock);
    state_->RequireFeatures("update topics");
    state_->method->UpdateTopics();
    state_->within.Clear();
    state_->dirty = true;
}

void Agent::Forget(const std::string& category) {
    std::unique_lock guard(state_->lock);
    state_->RequireFeatures("forget");
    const int index = state_->Index(category);
    if (index < 0) throw InvalidArgument("forget: no category '" + category + "'");
    state_->Remove(index);
}

void Agent::Rename(const std::string& old_name, const std::string& new_name) {
    std::unique_lock guard(state_->lock);
    state_->RequireFeatures("rename");
    const int index = state_->Index(old_name);
    if (index < 0) throw InvalidArgument("rename: no category '" + old_name + "'");
    if (new_name.empty() || new_name == kUnknown) {
        throw InvalidArgument("rename: '" + new_name + "' cannot be a category name");
    }
    if (new_name == old_name) return;
    if (state_->Index(new_name) >= 0) {
        throw InvalidArgument("rename: a category '" + new_name + "' exists already");
    }
    state_->names[index] = new_name;
}

std::vector<std::string> Agent::Categories() const {
    std::shared_lock guard(state_->lock);
    return state_->names;
}

std::vector<double> Agent::CategorySpreads() const {
    std::shared_lock guard(state_->lock);
    return state_->CurrentScales().category_spread;
}

DistanceScales Agent::Scales() const {
    std::shared_lock guard(state_->lock);
    return state_->Public(state_->CurrentScales());
}

int Agent::InstanceCount(const std::string& category) const {
    std::shared_lock guard(state_->lock);
    const int index = state_->Index(category);
    return index < 0 ? 0 : state_->method->NumInstances(index);
}

int Agent::TotalInstances() const {
    std::shared_lock guard(state_->lock);
    int total = 0;
    for (int c = 0; c < state_->method->NumCategories(); ++c) {
        total += state_->method->NumInstances(c);
    }
    return total;
}

const AgentParams& Agent::params() const { return state_->params; }
const representation::Method& Agent::method() const { return *state_->method; }

void Agent::AttachFeatures(std::vector<std::vector<features::ViewFeatures>> views) {
    std::unique_lock guard(state_->lock);
    state_->method->AttachFeatures(std::move(views));
}

bool Agent::HasFeatures() const {
    std::shared_lock guard(state_->lock);
    return state_->method->HasFeatures();
}

std::vector<int> Agent::FeaturesNeededToTeach(const std::string& category) const {
    std::shared_lock guard(state_->lock);
    return state_->FeaturesNeededToTeach(category);
}

void Agent::AttachFeatures(int category, std::vector<features::ViewFeatures> views) {
    std::unique_lock guard(state_->lock);
    state_->method->AttachFeatures(category, std::move(views));
}

bool Agent::HasFeatures(int category) const {
    std::shared_lock guard(state_->lock);
    return state_->method->HasFeatures(category);
}

void Agent::SetThreads(int threads) {
    std::unique_lock guard(state_->lock);
    state_->method->SetThreads(threads);
}

}  // namespace oe3d::learning

namespace oe3d::learning::detail {

MeasuredScales AgentProbe::Scales(const Agent& agent) {
    std::shared_lock guard(agent.state_->lock);
    const auto& scales = agent.state_->CurrentScales();
    MeasuredScales measured{agent.state_->Public(scales)};
    measured.recomputed = scales.recomputed;
    return measured;
}

MeasuredScales AgentProbe::ComputeScales(const Agent& agent, std::int64_t pair_budget) {
    std::shared_lock guard(agent.state_->lock);
    const auto scales =
        agent.state_->within.Compute(agent.state_->Inputs(), pair_budget, /*kept=*/false);
    MeasuredScales measured{agent.state_->Public(scales)};
    measured.recomputed = scales.recomputed;
    return measured;
}

}  // namespace oe3d::learning::detail
