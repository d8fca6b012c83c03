// Agent::State (agent.h): everything an agent holds, and the operations on it that the public
// members lock around. Its saved form is in agent_format.cpp, its scales in scales.h.
#pragma once

#include <memory>
#include <mutex>
#include <shared_mutex>
#include <span>
#include <string>
#include <vector>

#include "channel.h"
#include "oe3d/learning/agent.h"
#include "scales.h"

namespace oe3d::learning {

// `lock` is the one-writer-many-readers lock; `cache_lock` guards the lazily learned distance
// scales, which concurrent readers may (re)compute.
struct Agent::State {
    AgentParams params;
    std::unique_ptr<representation::Method> method;
    std::vector<std::string> names;  // index = the method's category index
    // The channels that are on (detail::ChannelsOn(params)), with what the agent keeps of them.
    std::vector<detail::HeldChannel> channels;
    mutable std::shared_mutex lock;

    // Learned from the stored instances; recomputed when instances change (dirty).
    mutable std::mutex cache_lock;
    mutable bool dirty = true;
    mutable detail::Scales scales;
    detail::WithinDistances within;

    // The channels that are on for `params`, holding nothing yet.
    void HoldChannels();

    int Index(const std::string& name) const;
    bool UsesChannels() const { return !channels.empty(); }
    bool NeedsScales() const { return UsesChannels() || params.unknown_threshold > 0.0; }
    detail::ScaleInputs Inputs() const;

    void RequireFeatures(const char* change) const;

    // Distances from a target (its shape distances and its channels' values) to every stored
    // instance, combined as shape / s_shape + sum of weight x distance / s_channel over the
    // channels that are on; a channel is left out where either view lacks it.
    std::vector<std::vector<double>> Combined(std::vector<std::vector<double>> shape,
                                              const features::ViewFeatures& target,
                                              const detail::Scales& s) const;

    // The scales, brought up to date (thread-safe for concurrent readers).
    const detail::Scales& CurrentScales() const;

    // The categories whose stored features teaching `category` reads.
    std::vector<int> FeaturesNeededToTeach(const std::string& category) const;

    // Stores `views` as instances of `category` (a new one when it is the count so far).
    void Add(int category, std::span<const features::ViewFeatures> views);
    void Remove(int category);

    // The public form of `s`: each channel's scale under its name, 1 for a channel that is off.
    DistanceScales Public(const detail::Scales& s) const;
};

}  // namespace oe3d::learning
