// The teaching page's click-to-answers round trip (issue 17): POST /api/teach of one object of
// mOSD learn36 (640x480, six objects, already segmented: the page shows a scene before a person
// clicks it) followed by the recognition of every object of the scene with the new memory, as
// server::Api answers it (the HTTP side adds a local socket write). The memory: the server's
// default (hybrid at the paper's defaults), created by the first teach from learn0's objects,
// then taught learn0 object 0 (box) and learn42 object 0 (tin), as the browser test does; each
// iteration teaches one more instance (box or tin, alternately), so the memory grows from 2 to
// 22 instances over the 20 iterations, as in a teaching session. Recognition runs over the
// objects on ServerParams::threads = 2.
//
//   build/benchmarks/oe3d_server_benchmark   (OE3D_DATA_DIR overrides the data)
//
// Counters: server_ms, the round trip the API measures itself (teach + every answer), and
// teach_ms, its teach part (the memory's transaction, fsync included).
#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "oe3d/server/api.h"
#include "test_data.h"

namespace {

using namespace oe3d;
using nlohmann::json;

struct Fixture {
    std::unique_ptr<oe3d::testing::TempDir> dir;
    std::unique_ptr<server::Api> api;
    std::string error;
};

server::Response Post(server::Api& api, const std::string& path, const json& body) {
    return api.Handle({"POST", path, {}, body.dump()});
}

Fixture& Data() {
    static Fixture fixture = [] {
        Fixture f;
        const auto scenes = oe3d::testing::FindData("mosd_learn");
        if (!scenes) {
            f.error = "data not found: " + (oe3d::testing::DataRoot() / "mosd_learn").string();
            return f;
        }
        f.dir = std::make_unique<oe3d::testing::TempDir>();
        server::ServerParams params;
        params.memory = *f.dir / "bench.oe3d";
        params.scenes = *scenes;
        params.create = learning::AgentParams{};
        params.threads = 2;
        f.api = std::make_unique<server::Api>(params);
        for (const auto& [scene, category] :
             {std::pair{"learn0.pcd", "box"}, {"learn42.pcd", "tin"}}) {
            const auto r = Post(*f.api, "/api/teach",
                                {{"scene", scene}, {"object", 0}, {"category", category}});
            if (r.status != 200) f.error = r.body;
        }
        const auto shown = f.api->Handle({"GET", "/api/scenes/learn36.pcd", {}, ""});
        if (shown.status != 200) {
            f.error = shown.body;
        } else if (json::parse(shown.body)["objects"].size() != 6) {
            f.error = "learn36 is no longer six objects";
        }
        return f;
    }();
    return fixture;
}

void BM_ClickToAnswers(benchmark::State& state) {
    Fixture& f = Data();
    if (!f.error.empty()) {
        state.SkipWithError(f.error.c_str());
        return;
    }
    int i = 0;
    double server_ms = 0.0, teach_ms = 0.0;
    for (auto _ : state) {
        const auto r = Post(*f.api, "/api/teach",
                            {{"scene", "learn36.pcd"},
                             {"object", i % 6},
                             {"category", i % 2 == 0 ? "box" : "tin"}});
        if (r.status != 200) {
            state.SkipWithError(r.body.c_str());
            return;
        }
        const json body = json::parse(r.body);
        server_ms += body["taught"]["round_trip_ms"].get<double>();
        teach_ms += body["taught"]["change_ms"].get<double>();
        benchmark::DoNotOptimize(body);
        ++i;
    }
    state.counters["server_ms"] = server_ms / i;
    state.counters["teach_ms"] = teach_ms / i;
    state.counters["objects"] = 6;
}
BENCHMARK(BM_ClickToAnswers)->Iterations(20)->Unit(benchmark::kMillisecond)->UseRealTime();

// The answers alone: GET /api/scenes/learn36.pcd with the scene cached (what every other
// browser showing the scene asks after a change).
void BM_SceneAnswers(benchmark::State& state) {
    Fixture& f = Data();
    if (!f.error.empty()) {
        state.SkipWithError(f.error.c_str());
        return;
    }
    for (auto _ : state) {
        const auto r = f.api->Handle({"GET", "/api/scenes/learn36.pcd", {}, ""});
        if (r.status != 200) {
            state.SkipWithError(r.body.c_str());
            return;
        }
        benchmark::DoNotOptimize(r);
    }
}
BENCHMARK(BM_SceneAnswers)->Iterations(20)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
