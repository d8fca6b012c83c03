// oe3d init MEMORY --method M --pool DIR_OR_LIST [--<parameter> VALUE ...]: creates a memory.
#include <cstdio>

#include "agent_options.h"
#include "command.h"
#include "memory_common.h"
#include "oe3d/core/error.h"
#include "oe3d/io/dataset.h"

namespace oe3d::cli {
namespace {

struct InitOptions {
    MemoryOptions common;
    std::string pool;
    std::string seed;  // empty = the agent's default
    AgentOptions agent;
};

int RunInit(const InitOptions& options) {
    learning::AgentParams params = options.agent.Params();
    if (!options.seed.empty()) params.Set("seed", options.seed);
    params.Validate();
    auto given = options.agent.Given();
    if (!options.seed.empty()) given.push_back("seed");
    params.RejectIgnored(given);
    const bool needs_pool = representation::NeedsPool(params.method.method);
    if (needs_pool && options.pool.empty()) {
        throw InvalidArgument("init: method " + params.method.method +
                              " needs --pool DIR_OR_LIST (the views its shared dictionary is "
                              "learned from)");
    }
    if (std::filesystem::exists(options.common.memory)) {
        throw InvalidInput(options.common.memory + ": already exists; refusing to overwrite it");
    }
    FeatureMatrix pool;
    std::size_t pool_views = 0;
    if (!options.pool.empty()) {
        const io::Dataset dataset = std::filesystem::is_directory(options.pool)
                                        ? io::LoadDataset(options.pool)
                                        : io::LoadViewList(options.pool);
        std::vector<std::string> paths;
        for (const auto& view : dataset.views) paths.push_back(view.path.string());
        const auto views = LoadViews(paths, params.Extraction(), params.method.threads);
        pool = representation::StackPool(views);
        pool_views = views.size();
    }
    memory::Memory memory = memory::Memory::Create(
        options.common.memory, params, pool, options.pool.empty() ? std::string() : options.pool,
        options.common.Timeout());
    if (options.common.json) {
        nlohmann::json params_json = nlohmann::json::object();
        for (const auto& [name, value] : params.Fields()) params_json[name] = value;
        PrintJson({{"memory", options.common.memory},
                   {"method", params.method.method},
                   {"pool_views", pool_views},
                   {"pool_spin_images", pool.rows()},
                   {"params", params_json}});
    } else {
        std::printf("created %s: method %s, pool of %zu views (%ld spin images)\n",
                    options.common.memory.c_str(), params.method.method.c_str(), pool_views,
                    static_cast<long>(pool.rows()));
    }
    return 0;
}

std::function<int()> SetupInit(CLI::App& app) {
    auto options = std::make_shared<InitOptions>();
    AddMemoryOptions(app, options->common);
    app.add_option("--pool", options->pool,
                   "Dataset folder or list file of the views the shared dictionary is learned "
                   "from (not needed for race)");
    app.add_option("--seed", options->seed,
                   "Seed of every random choice: here the method's (agent parameter seed; "
                   "default " +
                       std::to_string(learning::AgentParams{}.method.seed) + ")")
        ->type_name("SEED");
    // Every other agent parameter is an option, with the paper's default.
    options->agent.Add(app, AgentOptions::Fields::kAll, {"seed"});
    SetExample(app,
               "oe3d init kitchen.oe3d --method hybrid --pool restaurant20 --specific-words 70");
    return [options] { return RunInit(*options); };
}

}  // namespace

OE3D_COMMAND("init", "Create a new memory file with a method and its parameters", SetupInit);

}  // namespace oe3d::cli
