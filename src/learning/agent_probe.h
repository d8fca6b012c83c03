// What the tests and experiments measure of an agent beyond its public interface: the scales'
// computation with another pair budget, and how many categories a computation compared.
#pragma once

#include <cstdint>

#include "oe3d/learning/agent.h"

namespace oe3d::learning::detail {

struct MeasuredScales : DistanceScales {
    // The categories whose within-category distances the computation compared; the others'
    // were kept from before (a change compares again only the categories it changed, for the
    // methods whose changes stay within a category: Method::ChangesOnlyItsCategory).
    int recomputed = 0;
};

struct AgentProbe {
    // Agent::Scales, with what its computation compared.
    static MeasuredScales Scales(const Agent& agent);
    // The scales computed afresh comparing every pair up to `pair_budget` pairs and a sample
    // beyond (the agent's budget is kScalePairBudget, 2^17), keeping nothing: for measuring the
    // sampled estimate against the exact one, and the kept distances against fresh ones.
    static MeasuredScales ComputeScales(const Agent& agent, std::int64_t pair_budget);
};

}  // namespace oe3d::learning::detail
