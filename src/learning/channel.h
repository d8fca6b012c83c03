// The agent's channels: distances between two views beside the method's shape distance.
//
// The combined distance (Agent::Recognize) is shape / s_shape + sum over the channels that are
// on (weight > 0) of weight x distance / s_channel, each scale the median of its channel's
// distances over within-category pairs (scales.h); a channel a view lacks adds nothing. A
// channel is one Channel, defined in its own file and named by one row of the agent's
// parameter table (its weight, agent_params.cpp), which is also its place in this order: the
// order the combined distance adds them in and a saved state records them in.
#pragma once

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/core/types.h"
#include "oe3d/features/features.h"
#include "oe3d/learning/agent.h"

namespace oe3d::learning::detail {

struct Channel {
    // Its name in a saved state's record of the channels it holds ("colour").
    std::string_view name;
    // Its weight (0 = off).
    double AgentParams::*weight;
    // True when it reads ViewFeatures::esf (which is then extracted: AgentParams::ReadsEsf).
    bool reads_esf;
    // The feature fields only it reads: AgentParams::RejectIgnored refuses them while it is off.
    std::span<const std::string_view> feature_fields;
    // What the agent keeps of a view: empty when the view lacks it.
    Vector (*value)(const features::ViewFeatures& view);
    // The distance between two kept values; nullopt when either view lacks it.
    std::optional<double> (*distance)(const Vector& a, const Vector& b);
    // One kept value in a saved state, and back: decode calls in.Fail for a value the channel
    // cannot hold (a corrupt state), so that no distance can turn NaN.
    void (*encode)(const Vector& value, ByteWriter& out);
    Vector (*decode)(ByteReader& in);
};

// Every channel, in order (the rows of the agent's parameter table that are channel weights).
std::span<const Channel* const> Channels();
// The channel named `name`, or nullptr.
const Channel* FindChannel(std::string_view name);

// The channels that are on for `params`, in order.
std::vector<const Channel*> ChannelsOn(const AgentParams& params);

// The helpers of the channels over normalised histograms (colour, ESF): chi-squared, nullopt
// when either is empty (or they differ in length); PutVector; GetVector, refusing a bin outside
// [0, 1] ("a <what> histogram has a bin outside [0, 1]": a huge bin makes chi2 inf / inf = NaN).
std::optional<double> HistogramChiSquared(const Vector& a, const Vector& b);
void EncodeHistogram(const Vector& histogram, ByteWriter& out);
Vector DecodeHistogram(ByteReader& in, std::string_view what);

// Each channel's definition, in its own file.
extern const Channel kColourChannel;  // colour_channel.cpp
extern const Channel kEsfChannel;     // esf_channel.cpp
extern const Channel kSizeChannel;    // size_channel.cpp

// A channel that is on, with what the agent keeps of it per instance.
struct HeldChannel {
    const Channel* channel = nullptr;
    double weight = 0.0;
    // values[c][i]: instance i of category c (empty where the view had none).
    std::vector<std::vector<Vector>> values;
    // encoded[c]: category c's values as a saved state holds them (Channel::encode of each, in
    // order), kept so that a save writes them as they are (ByteWriter::PutShared).
    std::vector<SharedBytes> encoded;

    // Keeps `view`'s value as the next instance of category c (a new category when c is the
    // count so far).
    void Add(int c, const features::ViewFeatures& view);
    void Erase(int c);
    // Reads count values of a new category (Channel::decode each), keeping their bytes.
    void Read(ByteReader& in, std::size_t count);
};

}  // namespace oe3d::learning::detail
