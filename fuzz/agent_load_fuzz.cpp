// libFuzzer target: learning::Agent::Load on arbitrary state bytes and instance features (the
// layout is in agent_inputs.h) must return an agent or throw an oe3d::Error; a returned agent
// must recognize (agent_probe.h). Anything else (a crash, a sanitizer report, another
// exception, a huge allocation, a hang) is a bug in a decoder.
#include <cstddef>
#include <cstdint>
#include <optional>

#include "agent_inputs.h"
#include "agent_probe.h"
#include "oe3d/core/error.h"
#include "oe3d/learning/agent.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto blobs = oe3d::fuzz::SplitBlobs({data, size}, 2);
    std::optional<oe3d::learning::Agent> agent;
    try {
        auto views = oe3d::fuzz::GetViews(blobs[1]);
        oe3d::ByteReader in(blobs[0], "fuzz: agent state");
        agent.emplace(oe3d::learning::Agent::Load(in, std::move(views)));
        in.ExpectEnd();
    } catch (const oe3d::Error&) {
        return 0;
    }
    oe3d::fuzz::Probe(*agent);
    return 0;
}
