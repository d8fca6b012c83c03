// An agent's state and caches in the layouts of the versions before the record of channels
// (src/learning/agent_format.cpp describes them), made from what the agent saves now: the
// tests read them back, and fuzz/make_agent_seeds.cpp seeds the decoders with them. The
// earlier versions hold the colour histograms (and, in caches, the colour scale and distances)
// whatever the colour weight, so an agent with a channel on needs its colour channel on to be
// written in them.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/learning/agent.h"

namespace oe3d::testing {

// The state version and caches version an agent with these channels wrote before version 5:
// state 1, 2 or 3 (4 without any channel); caches the state's (1 without any channel), or 4
// with the within-category distances.
inline std::uint32_t LegacyStateVersion(const learning::AgentParams& params) {
    if (params.size_weight > 0.0) return 3;
    if (params.esf_weight > 0.0) return 2;
    return params.colour_weight > 0.0 ? 1 : 4;
}

// Agent::Save's content in the layout of `version` (1-4; LegacyStateVersion, or 1 for an
// agent without channels: v1 then holds `colours[c][i]`, the histograms it was taught).
inline std::vector<std::uint8_t> LegacyState(const learning::Agent& agent, std::uint32_t version,
                                             const std::vector<std::vector<Vector>>& colours = {}) {
    const auto& params = agent.params();
    const bool esf = params.esf_weight > 0.0;
    const bool size = params.size_weight > 0.0;
    if ((esf || size) && !(params.colour_weight > 0.0)) {
        throw InvalidArgument("legacy state: a channel on without the colour channel");
    }
    ByteWriter saved;
    agent.Save(saved);
    ByteReader in(saved.bytes(), "state");
    if (in.ExpectHeader("OEAG", 5) != 5) throw FormatError("legacy: not a version 5 state");
    ByteWriter out;
    out.Header("OEAG", version);
    const auto fields = in.Get<std::uint64_t>();
    out.Put<std::uint64_t>(fields);
    for (std::uint64_t f = 0; f < 2 * fields; ++f) out.PutString(in.GetString());
    std::vector<std::string> channels(in.Get<std::uint64_t>());
    for (auto& name : channels) name = in.GetString();
    const auto categories = in.Get<std::uint64_t>();
    out.Put<std::uint64_t>(categories);
    for (std::uint64_t c = 0; c < categories; ++c) {
        out.PutString(in.GetString());
        const auto count = in.Get<std::uint64_t>();
        out.Put<std::uint64_t>(count);
        std::vector<Vector> colour(count);
        std::vector<Vector> esf_of(count);
        std::vector<float> radii(count);
        for (const auto& name : channels) {
            for (std::uint64_t i = 0; i < count; ++i) {
                if (name == "colour") colour[i] = in.GetVector();
                if (name == "esf") esf_of[i] = in.GetVector();
                if (name == "size") radii[i] = in.Get<float>();
            }
        }
        if (version != 4) {
            for (std::uint64_t i = 0; i < count; ++i) {
                out.PutVector(channels.empty() ? colours.at(c).at(i) : colour[i]);
            }
        }
        if (esf) {
            for (const auto& histogram : esf_of) out.PutVector(histogram);
        }
        if (size) out.PutArray<float>(radii);
    }
    agent.method().Save(out);
    return out.Release();
}

// Agent::SaveCaches' content in the layout of `version`: 1-3 (the state's version; the scales
// alone) or 4 (the scales and the within-category distances). The agent must have its scales
// (a channel on, or the unknown threshold) and, with a channel on, the colour channel on.
inline std::vector<std::uint8_t> LegacyCaches(const learning::Agent& agent, std::uint32_t version) {
    const auto& params = agent.params();
    const bool esf = params.esf_weight > 0.0;
    const bool size = params.size_weight > 0.0;
    const bool any = params.colour_weight > 0.0 || esf || size;
    if (any && !(params.colour_weight > 0.0)) {
        throw InvalidArgument("legacy caches: a channel on without the colour channel");
    }
    ByteWriter saved;
    agent.SaveCaches(saved);
    ByteReader in(saved.bytes(), "caches");
    if (in.ExpectHeader("OEAC", 5) != 5) throw FormatError("legacy: not version 5 caches");
    std::vector<std::string> channels(in.Get<std::uint64_t>());
    for (auto& name : channels) name = in.GetString();
    const auto what = in.Get<std::uint8_t>();
    if ((what & 1) == 0) throw FormatError("legacy: caches without scales");
    ByteWriter out;
    out.Header("OEAC", version);
    out.Put<std::uint8_t>(version == 4 ? (esf ? 1 : 0) | (size ? 2 : 0) : 1);
    const double shape = in.Get<double>();
    std::vector<double> scales(channels.size());
    for (auto& scale : scales) scale = in.Get<double>();
    const auto scale_of = [&](const char* name) {
        for (std::size_t k = 0; k < channels.size(); ++k) {
            if (channels[k] == name) return scales[k];
        }
        return 1.0;
    };
    out.Put<double>(shape);
    out.Put<double>(scale_of("colour"));
    if (esf) out.Put<double>(scale_of("esf"));
    if (size) out.Put<double>(scale_of("size"));
    const auto spreads = in.GetArray<double>();
    out.PutArray<double>(spreads);
    if (version == 4) {
        if ((what & 2) == 0) throw FormatError("legacy: caches without distances");
        const std::size_t slots = 1 + channels.size();
        // The v4 lists and front columns: shape, colour (with any channel), ESF, size.
        const char* kNames[] = {"colour", "esf", "size"};
        for (std::size_t c = 0; c < spreads.size(); ++c) {
            out.Put<std::uint32_t>(in.Get<std::uint32_t>());
            out.PutArray<std::int32_t>(in.GetArray<std::int32_t>());
            std::vector<std::vector<double>> lists(slots);
            for (auto& list : lists) list = in.GetArray<double>();
            const auto front_start = in.GetArray<std::uint32_t>();
            const auto front = in.GetArray<double>();
            out.PutArray<double>(lists[0]);
            std::vector<int> slot_of = {0};
            for (const char* name : kNames) {
                int slot = -1;
                for (std::size_t k = 0; k < channels.size(); ++k) {
                    if (channels[k] == name) slot = static_cast<int>(k) + 1;
                }
                slot_of.push_back(slot);
                const bool recorded = std::string(name) == "colour" ? any : slot > 0;
                if (recorded) out.PutArray<double>(lists.at(slot));
            }
            out.PutArray<std::uint32_t>(front_start);
            std::vector<double> columns;
            for (std::size_t p = 0; p < front.size() / slots; ++p) {
                for (const int slot : slot_of) {
                    columns.push_back(slot >= 0 ? front[p * slots + slot]
                                                : std::numeric_limits<double>::quiet_NaN());
                }
            }
            out.PutArray<double>(columns);
        }
    }
    agent.method().SaveCaches(out);
    return out.Release();
}

}  // namespace oe3d::testing
