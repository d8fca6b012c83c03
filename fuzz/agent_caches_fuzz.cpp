// libFuzzer target: learning::Agent::LoadWithoutFeatures (what recognition from a memory file
// reads: the state and caches blobs, the category table's instance counts; the layout is in
// agent_inputs.h) must return an agent, nullopt (race) or throw an oe3d::Error; a returned
// agent must recognize (agent_probe.h). Anything else is a bug in a decoder.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "agent_inputs.h"
#include "agent_probe.h"
#include "oe3d/core/error.h"
#include "oe3d/learning/agent.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto blobs = oe3d::fuzz::SplitBlobs({data, size}, 3);
    const std::vector<int> counts(blobs[0].begin(), blobs[0].end());
    std::optional<oe3d::learning::Agent> agent;
    try {
        oe3d::ByteReader state(blobs[1], "fuzz: agent state");
        oe3d::ByteReader caches(blobs[2], "fuzz: agent caches");
        agent = oe3d::learning::Agent::LoadWithoutFeatures(state, caches, counts);
        if (!agent) return 0;
        state.ExpectEnd();
        caches.ExpectEnd();
    } catch (const oe3d::Error&) {
        return 0;
    }
    oe3d::fuzz::Probe(*agent);
    return 0;
}
