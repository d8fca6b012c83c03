#include "oe3d/server/api.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/memory/memory.h"
#include "test_data.h"

namespace oe3d::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Response Get(Api& api, const std::string& path) { return api.Handle({"GET", path, {}, ""}); }

Response Post(Api& api, const std::string& path, const json& body) {
    return api.Handle({"POST", path, {}, body.dump()});
}

json Body(const Response& response) { return json::parse(response.body); }

ServerParams Params(const fs::path& memory, const fs::path& scenes, const std::string& method) {
    ServerParams params;
    params.memory = memory;
    params.scenes = scenes;
    learning::AgentParams create;
    create.method.method = method;
    params.create = create;
    return params;
}

std::vector<std::pair<std::string, int>> Categories(Api& api) {
    std::vector<std::pair<std::string, int>> list;
    const json body = Body(Get(api, "/api/categories"));
    for (const auto& c : body["categories"]) {
        list.emplace_back(c["name"], c["instances"]);
    }
    return list;
}

TEST(ServerParams, Validate) {
    ServerParams params;
    params.unknown_threshold = -1.0;
    EXPECT_THROW(params.Validate(), InvalidArgument);
    params.unknown_threshold = 0.0;
    params.max_cached_scenes = 0;
    EXPECT_THROW(params.Validate(), InvalidArgument);
}

TEST(Api, RefusesAMissingMemoryWithoutCreateAndAMissingFolder) {
    testing::TempDir dir;
    ServerParams params;
    params.memory = dir / "m.oe3d";
    EXPECT_THROW(Api{params}, InvalidInput);
    params.create = learning::AgentParams{};
    params.scenes = dir / "nowhere";
    EXPECT_THROW(Api{params}, IoError);
    std::ofstream(dir / "junk.oe3d") << "not a memory";
    params.memory = dir / "junk.oe3d";
    params.scenes.clear();
    EXPECT_THROW(Api{params}, FormatError);
}

TEST(Api, AnswersEveryBadRequestWithAReasonAndChangesNothing) {
    testing::TempDir dir;
    const fs::path memory = dir / "m.oe3d";
    Api api(Params(memory, dir.path(), "bow"));
    struct Case {
        std::string method, path, body;
        int status;
    };
    const std::vector<Case> cases = {
        {"GET", "/api/nothing", "", 404},
        {"DELETE", "/api/categories", "", 405},
        {"GET", "/api/teach", "", 405},
        {"POST", "/api/teach", "{", 400},
        {"POST", "/api/teach", R"({"scene": "a.pcd", "object": 0, "category": "mug"})", 404},
        {"POST", "/api/teach", R"({"scene": "../a.pcd", "object": 0, "category": "mug"})", 400},
        {"POST", "/api/forget", R"({"category": "mug"})", 404},
        {"POST", "/api/rename", R"({"from": "mug", "to": "cup"})", 404},
        {"GET", "/api/scenes/..", "", 400},
        {"GET", "/api/scenes/a.pcd/image.png", "", 404},
        {"GET", "/api/scenes/a.pcd/other", "", 404},
        {"POST", "/api/scenes", "", 400},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.method + " " + c.path + " " + c.body);
        const Response response = api.Handle({c.method, c.path, {}, c.body});
        EXPECT_EQ(response.status, c.status);
        const json body = Body(response);
        ASSERT_TRUE(body.contains("error"));
        EXPECT_EQ(body["error"].get<std::string>().find('\n'), std::string::npos);
    }
    EXPECT_FALSE(fs::exists(memory));
    const Response upload =
        api.Handle({"POST", "/api/scenes", {{"name", "x.pcd"}}, "garbage, not a PCD"});
    EXPECT_EQ(upload.status, 400);
    EXPECT_EQ(Body(Get(api, "/api/scenes"))["scenes"].size(), 0u);
}

// A fresh memory taught by clicks on mOSD scenes: the first teach creates it; the answers of
// every object come back with each change; bad requests change nothing.
TEST(Api, TeachesCorrectsForgetsAndRenames) {
    const auto scenes = OE3D_DATA_OR_SKIP("mosd_learn");
    testing::TempDir dir;
    const fs::path memory = dir / "m.oe3d";
    Api api(Params(memory, scenes, "bow"));

    const json status = Body(Get(api, "/api/status"));
    EXPECT_FALSE(status["exists"]);
    EXPECT_EQ(status["method"], "bow");
    const json list = Body(Get(api, "/api/scenes"))["scenes"];
    ASSERT_EQ(list.size(), 45u);
    EXPECT_EQ(list[0]["name"], "learn0.pcd");
    EXPECT_EQ(list[2]["name"], "learn2.pcd");  // natural order, not learn10

    const Response shown = Get(api, "/api/scenes/learn0.pcd");
    ASSERT_EQ(shown.status, 200) << shown.body;
    const json scene = Body(shown);
    EXPECT_EQ(scene["image"]["view"], "camera");
    EXPECT_EQ(scene["image"]["width"], 640);
    ASSERT_EQ(scene["objects"].size(), 2u);
    for (const auto& object : scene["objects"]) {
        EXPECT_EQ(object["category"], "unknown");
        EXPECT_TRUE(object["distance"].is_null());
        EXPECT_FALSE(object["mask"].empty());
    }
    const Response png = Get(api, "/api/scenes/learn0.pcd/image.png");
    EXPECT_EQ(png.content_type, "image/png");
    EXPECT_EQ(png.body.substr(1, 3), "PNG");
    const Response points = Get(api, "/api/scenes/learn0.pcd/points");
    ASSERT_GE(points.body.size(), 4u);
    std::uint32_t n = 0;
    std::memcpy(&n, points.body.data(), 4);
    EXPECT_EQ(points.body.size(), 4 + 17 * std::size_t{n} + n % 2);

    // Teach object 0 of learn0, object 1 of learn0 as another category.
    Response taught =
        Post(api, "/api/teach", {{"scene", "learn0.pcd"}, {"object", 0}, {"category", "tall box"}});
    ASSERT_EQ(taught.status, 200) << taught.body;
    json t = Body(taught);
    EXPECT_TRUE(t["taught"]["memory_created"]);
    EXPECT_TRUE(t["taught"]["created"]);
    EXPECT_EQ(t["scene"]["objects"][0]["category"], "tall box");
    EXPECT_TRUE(fs::exists(memory));
    taught =
        Post(api, "/api/teach", {{"scene", "learn0.pcd"}, {"object", 1}, {"category", "flat box"}});
    ASSERT_EQ(taught.status, 200) << taught.body;
    t = Body(taught);
    EXPECT_FALSE(t["taught"]["memory_created"]);
    EXPECT_EQ(t["scene"]["objects"][0]["category"], "tall box");
    EXPECT_EQ(t["scene"]["objects"][1]["category"], "flat box");
    EXPECT_EQ(Categories(api),
              (std::vector<std::pair<std::string, int>>{{"tall box", 1}, {"flat box", 1}}));

    // Another scene: every answer is a taught category.
    const json other = Body(Get(api, "/api/scenes/learn14.pcd"));
    ASSERT_FALSE(other["objects"].empty());
    for (const auto& object : other["objects"]) {
        EXPECT_TRUE(object["category"] == "tall box" || object["category"] == "flat box");
        EXPECT_EQ(object["ranking"].size(), 2u);
    }

    // Bad requests change nothing.
    const auto generation = memory::Memory::Open(memory, memory::Mode::kRead).Info().generation;
    EXPECT_EQ(
        Post(api, "/api/teach", {{"scene", "learn0.pcd"}, {"object", 9}, {"category", "x"}}).status,
        404);
    EXPECT_EQ(
        Post(api, "/api/teach", {{"scene", "learn0.pcd"}, {"object", 0}, {"category", "unknown"}})
            .status,
        400);
    EXPECT_EQ(Post(api, "/api/rename", {{"from", "tall box"}, {"to", "flat box"}}).status, 409);
    EXPECT_EQ(memory::Memory::Open(memory, memory::Mode::kRead).Info().generation, generation);

    // Correct object 0 of learn14 to whatever it was not.
    const std::string answer = other["objects"][0]["category"];
    const std::string right = answer == "tall box" ? "flat box" : "tall box";
    const Response corrected =
        Post(api, "/api/correct", {{"scene", "learn14.pcd"}, {"object", 0}, {"category", right}});
    ASSERT_EQ(corrected.status, 200) << corrected.body;
    const json c = Body(corrected);
    EXPECT_EQ(c["corrected"]["previous_answer"], answer);
    EXPECT_EQ(c["scene"]["name"], "learn14.pcd");
    EXPECT_EQ(c["scene"]["objects"][0]["category"], right);

    // Rename and forget.
    ASSERT_EQ(Post(api, "/api/rename", {{"from", "flat box"}, {"to", "low box"}}).status, 200);
    ASSERT_EQ(Post(api, "/api/forget", {{"category", "tall box"}}).status, 200);
    const auto left = Categories(api);
    ASSERT_EQ(left.size(), 1u);
    EXPECT_EQ(left[0].first, "low box");
    EXPECT_EQ(left[0].second, right == "flat box" ? 2 : 1);
    // What another process sees.
    auto reopened = memory::Memory::Open(memory, memory::Mode::kRead);
    ASSERT_EQ(reopened.Categories().size(), 1u);
    EXPECT_EQ(reopened.Categories()[0].name, "low box");
}

TEST(Api, UploadsAreSegmentedBeforeTheyAreKept) {
    const auto path = OE3D_DATA_OR_SKIP("fixtures/scenes/mosd_test43.pcd");
    testing::TempDir dir;
    Api api(Params(dir / "m.oe3d", "", "bow"));
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const Response uploaded = api.Handle({"POST", "/api/scenes", {{"name", "t43.pcd"}}, bytes});
    ASSERT_EQ(uploaded.status, 201) << uploaded.body;
    const json scene = Body(uploaded);
    EXPECT_EQ(scene["source"], "upload");
    EXPECT_EQ(scene["image"]["view"], "top");  // unorganized: seen from above the table
    EXPECT_GE(scene["objects"].size(), 5u);
    EXPECT_EQ(api.Handle({"POST", "/api/scenes", {{"name", "t43.pcd"}}, bytes}).status, 409);
    // A cloud with no table: refused, not kept.
    const std::string flat =
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
        "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 1\n0 1 1\n1 0 1\n";
    const Response refused = api.Handle({"POST", "/api/scenes", {{"name", "flat.pcd"}}, flat});
    EXPECT_EQ(refused.status, 400) << refused.body;
    const json list = Body(Get(api, "/api/scenes"))["scenes"];
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0]["name"], "t43.pcd");
}

// Two browsers teaching at once through one server, and two servers on one memory file: every
// teach lands, or is told busy (503), and nothing is lost.
TEST(Api, ConcurrentTeachersAllLand) {
    const auto scenes = OE3D_DATA_OR_SKIP("mosd_learn");
    testing::TempDir dir;
    const fs::path memory = dir / "m.oe3d";
    Api first(Params(memory, scenes, "bow"));
    // The memory exists before the second server starts.
    ASSERT_EQ(Post(first, "/api/teach", {{"scene", "learn0.pcd"}, {"object", 0}, {"category", "a"}})
                  .status,
              200);
    Api second(Params(memory, scenes, "bow"));
    ASSERT_EQ(Get(first, "/api/scenes/learn1.pcd").status, 200);  // segmented before the race
    ASSERT_EQ(Get(second, "/api/scenes/learn1.pcd").status, 200);
    std::vector<int> statuses(6, 0);
    std::vector<std::thread> threads;
    for (int i = 0; i < 6; ++i) {
        threads.emplace_back([&, i] {
            Api& api = i % 3 == 2 ? second : first;
            statuses[static_cast<std::size_t>(i)] =
                Post(api, "/api/teach",
                     {{"scene", "learn1.pcd"}, {"object", i % 2}, {"category", i < 3 ? "b" : "c"}})
                    .status;
        });
    }
    for (auto& t : threads) t.join();
    int landed = 0;
    for (int s : statuses) {
        EXPECT_TRUE(s == 200 || s == 503) << s;
        landed += s == 200;
    }
    EXPECT_EQ(landed, 6);  // the lock waits 5 s: on this scale every teach lands
    int total = 0;
    for (const auto& [name, count] : Categories(second)) total += count;
    EXPECT_EQ(total, 1 + landed);
    EXPECT_EQ(memory::Memory::Open(memory, memory::Mode::kRead).Info().instances, 1 + landed);
}

}  // namespace
}  // namespace oe3d::server
