// The agent's saved form: Agent::Save and SaveCaches write the current version, Load and
// LoadWithoutFeatures read it and every earlier one.
//
// State, tag OEAG, version 5:
//   u64 n, then n (name, value) strings      AgentParams::Fields()
//   u64 m, then m strings                    the channels it holds: those on, in order
//   u64 categories, then per category        name, u64 instances, then for each channel it
//                                            holds each instance's value (Channel::encode)
//   the method's state                       representation::Method::Save
// Caches, tag OEAC, version 5:
//   u64 m, then m strings                    the channels, as the state's
//   u8 what                                  0, kScales, or kScales | kWithin
//   with kScales                             f64 shape scale, f64 per channel, array<f64>
//                                            the categories' spreads
//   with kWithin                             per category its within-category distances
//                                            (scales.h: a list per slot, a column per slot)
//   the method's caches                      representation::Method::SaveCaches
//
// Earlier versions, which name no channels: the version and the parameters imply them.
//   State v1: per category the colour histograms (PutVector each) after the instance count,
//   whatever the colour weight, and nothing else (no ESF or size channel). v2 (ESF on, size
//   off): then each instance's ESF histogram. v3 (size on): the ESF histograms when ESF is
//   on, then the radii (PutArray<float>). v4: v1 without the colour histograms (no channel
//   on). Caches v1-v3 (the state's version, v1 for no channel): u8 scales present, then the
//   shape and colour scales, the ESF scale with ESF on, the size scale with size on, the
//   spreads. Caches v4: u8 (1 ESF on | 2 size on), the same scales, then per category the
//   within-category distances with a list for shape, colour (with any channel on), ESF and
//   size (with theirs) and four front columns (shape, colour, ESF, size).
#include <cmath>
#include <cstdint>
#include <string>

#include "agent_state.h"
#include "oe3d/core/error.h"
#include "oe3d/core/text.h"

namespace oe3d::learning {
namespace {

constexpr std::uint32_t kStateVersion = 5;
constexpr std::uint32_t kCachesVersion = 5;
// State v4, caches v4: the last versions that name no channels.
constexpr std::uint32_t kNoColourVersion = 4;
constexpr std::uint32_t kWithinVersion = 4;

// The caches' `what`.
constexpr std::uint8_t kScales = 1;
constexpr std::uint8_t kWithin = 2;

// The slot of `channel` among the held ones (scales.h: 1 + its index), -1 when it is off.
int SlotOf(const std::vector<detail::HeldChannel>& held, const detail::Channel& channel) {
    for (std::size_t k = 0; k < held.size(); ++k) {
        if (held[k].channel == &channel) return static_cast<int>(k) + 1;
    }
    return -1;
}

// The version 1-3 of the state and caches of an agent with these channels on.
std::uint32_t LegacyVersion(const std::vector<detail::HeldChannel>& held) {
    if (SlotOf(held, detail::kSizeChannel) > 0) return 3;
    return SlotOf(held, detail::kEsfChannel) > 0 ? 2 : 1;
}

void PutChannels(ByteWriter& out, const std::vector<detail::HeldChannel>& held) {
    out.Put<std::uint64_t>(held.size());
    for (const auto& channel : held) out.PutString(channel.channel->name);
}

// Reads a record of channels; `of` (e.g. "a state") names the content in the error when they
// are not the channels `held` (those its parameters turn on).
void ExpectChannels(ByteReader& in, const std::vector<detail::HeldChannel>& held,
                    const std::string& of) {
    const auto count = in.Get<std::uint64_t>();
    if (count > detail::Channels().size()) in.Fail("implausible channel count");
    std::string names;
    bool same = count == held.size();
    for (std::uint64_t k = 0; k < count; ++k) {
        const std::string name = in.GetString();
        if (detail::FindChannel(name) == nullptr) in.Fail("unknown channel " + Quoted(name));
        same = same && held[k].channel->name == name;
        names += (names.empty() ? "" : ", ") + name;
    }
    if (!same) {
        in.Fail(of + " of other channels (" + (names.empty() ? "none" : names) +
                ") than its parameters turn on");
    }
}

// Category c of a state of version 1-4 (after its name and count).
void ReadLegacyCategory(ByteReader& in, std::uint32_t version,
                        std::vector<detail::HeldChannel>& held, std::size_t count) {
    const int colour = SlotOf(held, detail::kColourChannel);
    const int esf = SlotOf(held, detail::kEsfChannel);
    const int size = SlotOf(held, detail::kSizeChannel);
    if (version != kNoColourVersion) {
        if (colour > 0) {
            held[colour - 1].Read(in, count);
        } else {
            // Checked as the colour channel reads them, and dropped: nothing reads them.
            for (std::size_t i = 0; i < count; ++i) (void)detail::kColourChannel.decode(in);
        }
    }
    if (esf > 0) held[esf - 1].Read(in, count);
    if (size > 0) {
        const auto radii = in.GetArray<float>();
        if (radii.size() != count) in.Fail("radii of other instances");
        // Encoded as the size channel keeps them (a float each): checked as it decodes them.
        ByteWriter encoded;
        for (const float radius : radii) encoded.Put<float>(radius);
        ByteReader values(encoded.bytes(), in.what());
        try {
            held[size - 1].Read(values, count);
        } catch (const FormatError&) {
            in.Fail("a radius that is negative or not finite");
        }
    }
}

}  // namespace

void Agent::Save(ByteWriter& out) const {
    std::shared_lock guard(state_->lock);
    out.Header("OEAG", kStateVersion);
    const auto fields = state_->params.Fields();
    out.Put<std::uint64_t>(fields.size());
    for (const auto& [name, value] : fields) {
        out.PutString(name);
        out.PutString(value);
    }
    PutChannels(out, state_->channels);
    out.Put<std::uint64_t>(state_->names.size());
    for (std::size_t c = 0; c < state_->names.size(); ++c) {
        out.PutString(state_->names[c]);
        out.Put<std::uint64_t>(
            static_cast<std::uint64_t>(state_->method->NumInstances(static_cast<int>(c))));
        for (const auto& held : state_->channels) out.PutShared(held.encoded[c]);
    }
    state_->method->Save(out);
}

// Reads what Save wrote up to the method's state, checking it holds counts[c] instances of
// category c.
std::unique_ptr<Agent::State> Agent::ReadState(ByteReader& in, std::span<const int> counts) {
    const std::uint32_t version = in.ExpectHeader("OEAG", kStateVersion);
    AgentParams params = AgentParams::RecordBase();
    const auto field_count = in.Get<std::uint64_t>();
    if (field_count > 1000) in.Fail("implausible parameter count");
    for (std::uint64_t f = 0; f < field_count; ++f) {
        const std::string name = in.GetString();
        const std::string value = in.GetString();
        try {
            params.Set(name, value);
        } catch (const InvalidArgument& error) {
            in.Fail(std::string("bad parameter: ") + error.what());
        }
    }
    try {
        params.Validate();
    } catch (const InvalidArgument& error) {
        in.Fail(std::string("bad parameters: ") + error.what());
    }
    auto state = std::make_unique<State>();
    state->params = params;
    state->HoldChannels();
    if (version == kStateVersion) {
        ExpectChannels(in, state->channels, "a state");
    } else if (version != LegacyVersion(state->channels) &&
               !(version == kNoColourVersion && !state->UsesChannels())) {
        in.Fail("a state of another ESF or size channel setting");
    }
    const auto categories = in.Get<std::uint64_t>();
    if (categories != counts.size()) {
        in.Fail("saved " + std::to_string(categories) + " categories, given views for " +
                std::to_string(counts.size()));
    }
    for (std::uint64_t c = 0; c < categories; ++c) {
        state->names.push_back(in.GetString());
        const auto count = in.Get<std::uint64_t>();
        if (count != static_cast<std::uint64_t>(counts[c])) {
            in.Fail("category " + state->names.back() + ": saved " + std::to_string(count) +
                    " instances, given " + std::to_string(counts[c]));
        }
        if (version == kStateVersion) {
            for (auto& held : state->channels) held.Read(in, count);
        } else {
            ReadLegacyCategory(in, version, state->channels, count);
        }
    }
    state->method = representation::CreateEmptyMethod(params.method);
    return state;
}

Agent Agent::Load(ByteReader& in, std::vector<std::vector<features::ViewFeatures>> views) {
    std::vector<int> counts;
    for (const auto& category : views) counts.push_back(static_cast<int>(category.size()));
    auto state = ReadState(in, counts);
    state->method->Load(in, std::move(views));
    return Agent(std::move(state));
}

void Agent::SaveCaches(ByteWriter& out) const {
    std::shared_lock guard(state_->lock);
    const State& s = *state_;
    const bool with_scales = s.NeedsScales();
    const detail::Scales* scales = with_scales ? &s.CurrentScales() : nullptr;
    // Scales restored from caches without the distances they were taken from (earlier
    // versions) are written without them until a change compares them.
    const bool with_within = with_scales && s.within.Complete(s.method->NumCategories());
    out.Header("OEAC", kCachesVersion);
    PutChannels(out, s.channels);
    out.Put<std::uint8_t>(with_scales ? kScales | (with_within ? kWithin : 0) : 0);
    if (with_scales) {
        out.Put<double>(scales->shape);
        for (const double scale : scales->channels) out.Put<double>(scale);
        out.PutArray<double>(scales->category_spread);
    }
    if (with_within) {
        const auto inputs = s.Inputs();
        for (int c = 0; c < s.method->NumCategories(); ++c) s.within.Save(out, inputs, c);
    }
    s.method->SaveCaches(out);
}

std::optional<Agent> Agent::LoadWithoutFeatures(ByteReader& state_in, ByteReader& caches,
                                                std::span<const int> counts) {
    return LoadWithoutFeatures(
        state_in, [&caches]() -> ByteReader& { return caches; }, counts);
}

std::optional<Agent> Agent::LoadWithoutFeatures(ByteReader& state_in,
                                                const representation::CachesSource& caches_source,
                                                std::span<const int> counts) {
    auto state = ReadState(state_in, counts);
    State& s = *state;
    // The agent's part of the caches comes first: read when the method first asks for its part
    // (after it decoded its state), or after the method when it asked for none.
    ByteReader* reader = nullptr;
    const auto agent_caches = [&]() -> ByteReader& {
        if (reader != nullptr) return *reader;
        reader = &caches_source();
        ByteReader& caches = *reader;
        const std::uint32_t version = caches.ExpectHeader("OEAC", kCachesVersion);
        const std::size_t slots = 1 + s.channels.size();
        const int colour = SlotOf(s.channels, detail::kColourChannel);
        const int esf = SlotOf(s.channels, detail::kEsfChannel);
        const int size = SlotOf(s.channels, detail::kSizeChannel);
        bool with_scales = false;
        bool with_within = false;
        detail::WithinLayout layout = detail::WithinLayout::Current(slots);
        if (version == kCachesVersion) {
            ExpectChannels(caches, s.channels, "caches");
            const auto what = caches.Get<std::uint8_t>();
            if (what != 0 && what != kScales && what != (kScales | kWithin)) {
                caches.Fail("caches of an unknown kind");
            }
            with_scales = (what & kScales) != 0;
            with_within = (what & kWithin) != 0;
            if (with_scales && !s.NeedsScales()) {
                caches.Fail("distance scales the agent does not use");
            }
        } else if (version == kWithinVersion) {
            const auto channels = caches.Get<std::uint8_t>();
            if (channels != ((esf > 0 ? 1 : 0) | (size > 0 ? 2 : 0))) {
                caches.Fail("caches of another ESF or size channel setting");
            }
            if (!s.NeedsScales()) caches.Fail("distance scales the agent does not use");
            with_scales = with_within = true;
            layout.lists = {0};
            if (s.UsesChannels()) layout.lists.push_back(colour);
            if (esf > 0) layout.lists.push_back(esf);
            if (size > 0) layout.lists.push_back(size);
            layout.columns = {0, colour, esf, size};
        } else {
            if (version != LegacyVersion(s.channels)) {
                caches.Fail("caches of another ESF or size channel setting");
            }
            with_scales = caches.Get<std::uint8_t>() != 0;
        }
        if (with_scales) {
            // What WithinDistances::Compute makes: positive scales, finite non-negative spreads.
            bool plausible = true;
            const auto scale = [&] {
                const double value = caches.Get<double>();
                plausible = plausible && value > 0.0 && std::isfinite(value);
                return value;
            };
            s.scales.shape = scale();
            s.scales.channels.assign(s.channels.size(), 1.0);
            if (version == kCachesVersion) {
                for (double& value : s.scales.channels) value = scale();
            } else {
                // The colour scale, whatever the colour weight; ESF and size with theirs.
                const double colour_scale = scale();
                if (colour > 0) s.scales.channels[colour - 1] = colour_scale;
                if (esf > 0) s.scales.channels[esf - 1] = scale();
                if (size > 0) s.scales.channels[size - 1] = scale();
            }
            s.scales.category_spread = caches.GetArray<double>();
            if (s.scales.category_spread.size() != counts.size()) {
                caches.Fail("distance scales of other categories");
            }
            for (const double spread : s.scales.category_spread) {
                plausible = plausible && spread >= 0.0 && std::isfinite(spread);
            }
            if (!plausible) caches.Fail("implausible distance scales");
            if (with_within) s.within.Read(caches, counts, layout);
            s.dirty = false;
        } else if (s.NeedsScales()) {
            caches.Fail("the distance scales are missing");
        }
        return caches;
    };
    if (!s.method->LoadWithoutFeatures(state_in, agent_caches, counts)) return std::nullopt;
    agent_caches();
    return Agent(std::move(state));
}

}  // namespace oe3d::learning
