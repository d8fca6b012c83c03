// oe3d instances MEMORY [--category NAME] [--json]: every stored instance, with where it came
// from, when it was taught and its number of keypoints.
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

struct InstancesOptions {
    MemoryOptions common;
    std::string category;
};

int RunInstances(const InstancesOptions& options) {
    auto memory =
        memory::Memory::Open(options.common.memory, memory::Mode::kRead, options.common.Timeout());
    const auto instances = memory.Instances(options.category);
    if (options.common.json) {
        nlohmann::json list = nlohmann::json::array();
        for (const auto& instance : instances) {
            list.push_back({{"id", instance.id},
                            {"category", instance.category},
                            {"ordinal", instance.ordinal},
                            {"source", instance.source},
                            {"taught", instance.taught},
                            {"keypoints", instance.keypoints}});
        }
        PrintJson({{"memory", options.common.memory}, {"instances", list}});
        return 0;
    }
    // One line per instance: id, category, keypoints, time taught, source (last: may be empty).
    for (const auto& instance : instances) {
        std::printf("%lld\t%s\t%d\t%s\t%s\n", static_cast<long long>(instance.id),
                    instance.category.c_str(), instance.keypoints, instance.taught.c_str(),
                    instance.source.c_str());
    }
    return 0;
}

std::function<int()> SetupInstances(CLI::App& app) {
    auto options = std::make_shared<InstancesOptions>();
    AddMemoryOptions(app, options->common);
    app.add_option("--category", options->category, "Only the instances of this category");
    SetExample(app, "oe3d instances kitchen.oe3d --category mug --json");
    return [options] { return RunInstances(*options); };
}

}  // namespace

OE3D_COMMAND("instances", "List a memory's instances: id, category, keypoints, time taught, source",
             SetupInstances);

}  // namespace oe3d::cli
