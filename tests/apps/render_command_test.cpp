// `oe3d render` through the built program: an OBJ cube (centimetres, y up, a red material)
// written to a temporary folder, rendered into PCD files and a manifest; the same files whatever
// the thread count; views too near for the sensor listed without a file; one-line errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"

namespace oe3d::testing {
namespace {

namespace fs = std::filesystem;

class RenderCommand : public Cli {
  protected:
    void SetUp() override {
        mesh_ = dir_ / "cube.obj";
        std::ofstream(dir_ / "cube.mtl") << "newmtl red\nKd 0.8 0.1 0.1\n";
        // A 10 cm cube with y up, from 0 to 10 on each axis.
        std::ofstream obj(mesh_);
        obj << "mtllib cube.mtl\n";
        for (int i = 0; i < 8; ++i) {
            obj << "v " << ((i & 1) ? 10 : 0) << ' ' << ((i & 2) ? 10 : 0) << ' '
                << ((i & 4) ? 10 : 0) << '\n';
        }
        obj << "usemtl red\n"
               "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    }

    // POINTS of a PCD file's header.
    static long PointsOf(const fs::path& pcd) {
        std::ifstream in(pcd, std::ios::binary);
        std::string line;
        while (std::getline(in, line)) {
            if (line.rfind("POINTS ", 0) == 0) return std::stol(line.substr(7));
        }
        return -1;
    }

    static nlohmann::json Manifest(const fs::path& file) {
        return nlohmann::json::parse(Slurp(file));
    }

    fs::path mesh_;
};

TEST_F(RenderCommand, WritesViewsAndAManifestTheSameOnAnyThreadCount) {
    const std::vector<std::string> args = {"render", mesh_.string(), "--views", "6",    "--seed",
                                           "4",      "--scale",      "0.01",    "--up", "y"};
    auto one = args;
    one.insert(one.end(), {"--out", (dir_ / "one").string(), "--threads", "1"});
    auto two = args;
    two.insert(two.end(), {"--out", (dir_ / "two").string(), "--threads", "2"});
    const CliResult a = Run(one);
    ASSERT_EQ(a.code, 0) << a.err;
    ASSERT_EQ(Run(two).code, 0);
    EXPECT_NE(a.out.find("6 views, 6 written"), std::string::npos) << a.out;

    const nlohmann::json manifest = Manifest(dir_ / "one" / "cube_views.json");
    EXPECT_EQ(manifest["format_version"], 1);
    EXPECT_EQ(manifest["seed"], 4);
    ASSERT_EQ(manifest["views"].size(), 6u);
    // The cube turned z-up, 10 cm on each side.
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(manifest["size"][d].get<double>(), 0.1, 1e-6);
    for (const auto& view : manifest["views"]) {
        const std::string file = view["file"].get<std::string>();
        EXPECT_EQ(file, "cube_" + std::to_string(view["view"].get<int>()) + ".pcd");
        EXPECT_EQ(PointsOf(dir_ / "one" / file), view["points"].get<long>());
        EXPECT_GT(view["points"].get<long>(), 500);
        EXPECT_EQ(Slurp(dir_ / "one" / file), Slurp(dir_ / "two" / file)) << file;
        const double z = view["eye"][2].get<double>();
        EXPECT_GT(z, 0.05);
        EXPECT_NEAR(view["target"][2].get<double>(), 0.05, 1e-6);
    }
    EXPECT_EQ(Slurp(dir_ / "one" / "cube_views.json"), Slurp(dir_ / "two" / "cube_views.json"));
    // Another seed, other views.
    auto other = one;
    other[5] = "5";
    other[other.size() - 3] = (dir_ / "other").string();
    ASSERT_EQ(Run(other).code, 0);
    EXPECT_NE(Slurp(dir_ / "one" / "cube_0.pcd"), Slurp(dir_ / "other" / "cube_0.pcd"));
}

// Views from nearer than the Kinect's 0.4 m measure nothing: no file, "file": null, a note.
TEST_F(RenderCommand, ViewsWithoutPointsAreListedWithoutAFile) {
    const CliResult result =
        Run({"render", mesh_.string(), "--out", (dir_ / "out").string(), "--views", "12",
             "--distance", "0.15:0.9", "--scale", "0.01", "--up", "y", "--seed", "2"});
    ASSERT_EQ(result.code, 0) << result.err;
    const nlohmann::json manifest = Manifest(dir_ / "out" / "cube_views.json");
    int empty = 0;
    for (const auto& view : manifest["views"]) {
        const std::string index = std::to_string(view["view"].get<int>());
        if (view["points"] == 0) {
            ++empty;
            EXPECT_TRUE(view["file"].is_null());
            EXPECT_FALSE(fs::exists(dir_ / "out" / ("cube_" + index + ".pcd")));
            EXPECT_EQ(LinesWith(result.err, "view " + index + " measured no point").size(), 1u)
                << result.err;
        } else {
            EXPECT_TRUE(fs::exists(dir_ / "out" / view["file"].get<std::string>()));
        }
    }
    EXPECT_GT(empty, 0);
    EXPECT_LT(empty, 12);
}

TEST_F(RenderCommand, BadInputIsAOneLineError) {
    const std::string out = (dir_ / "bad").string();
    const auto render = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = {"render", mesh_.string(), "--out", out};
        args.insert(args.end(), extra.begin(), extra.end());
        return Run(args);
    };
    ExpectOneLineError(render({"--views", "0"}), 2, "--views 0");
    ExpectOneLineError(render({"--elevation", "0:40"}), 2, "--elevation 0:40");
    ExpectOneLineError(render({"--elevation", "40"}), 2, "expected MIN:MAX");
    ExpectOneLineError(render({"--distance", "1:0.5"}), 2, "--distance 1:0.5");
    ExpectOneLineError(render({"--scale", "0"}), 2, "--scale 0");
    ExpectOneLineError(render({"--up", "x"}), 2, "--up 'x'");
    ExpectOneLineError(render({"--fx", "-5"}), 2, "fx");
    ExpectOneLineError(render({"--width", "0"}), 2, "width");
    EXPECT_FALSE(fs::exists(out));

    ExpectOneLineError(Run({"render", (dir_ / "missing.obj").string(), "--out", out}), 1,
                       "missing.obj");
    std::ofstream(dir_ / "broken.obj") << "v 0 0 0\nf 1 2 3\n";
    ExpectOneLineError(Run({"render", (dir_ / "broken.obj").string(), "--out", out}), 1,
                       "broken.obj");
    // Every view nearer than the sensor's 0.4 m: no view measures the cube, no file is written.
    ExpectOneLineError(render({"--scale", "0.01", "--distance", "0.15:0.3"}), 1,
                       "no point of the mesh in any of the 10 views");
    EXPECT_TRUE(!fs::exists(out) || fs::is_empty(out));
}

}  // namespace
}  // namespace oe3d::testing
