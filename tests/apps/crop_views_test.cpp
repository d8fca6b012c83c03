// The command line on Washington RGB-D crop views (fixtures/wrgbd_crops, copied to a temporary
// folder): `dataset info` lists them with their objects as instances, `features` reads one, and
// a dataset with a bad view stops with a one-line error unless --skip-bad-views, which reports
// the view and goes on. Runs the built `oe3d` (OE3D_CLI_PATH).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_data.h"

namespace oe3d {
namespace {

namespace fs = std::filesystem;

struct Result {
    int code = -1;
    std::string out, err;
};

std::string Slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

Result RunCli(const fs::path& dir, const std::vector<std::string>& args) {
    std::string command = std::string("'") + OE3D_CLI_PATH + "'";
    for (const auto& arg : args) command += " '" + arg + "'";  // no quotes in these arguments
    command += " > '" + (dir / "stdout").string() + "' 2> '" + (dir / "stderr").string() + "'";
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(dir / "stdout"),
            Slurp(dir / "stderr")};
}

// Copies fixtures/wrgbd_crops/<relative>'s view (depth, colour, loc) to root/<relative>.
void CopyView(const fs::path& fixtures, const fs::path& root, const std::string& relative) {
    const fs::path depth = fixtures / relative;
    const std::string stem = depth.filename().string().substr(
        0, depth.filename().string().size() - std::string("_depthcrop.png").size());
    fs::create_directories((root / relative).parent_path());
    for (const char* suffix : {"_depthcrop.png", "_crop.png", "_loc.txt"}) {
        fs::copy_file(depth.parent_path() / (stem + suffix),
                      (root / relative).parent_path() / (stem + suffix));
    }
}

TEST(CropViews, DatasetInfoFeaturesAndBadViews) {
    const fs::path fixtures = OE3D_DATA_OR_SKIP("fixtures/wrgbd_crops");
    testing::TempDir dir;
    const fs::path data = dir / "data";
    for (const char* view :
         {"ball/ball_1/ball_1_1_2_depthcrop.png", "ball/ball_2/ball_2_2_30_depthcrop.png",
          "spray/spray_1/spray_1_1_2_depthcrop.png", "spray/spray_3/spray_3_2_30_depthcrop.png"}) {
        CopyView(fixtures, data, view);
    }
    Result info = RunCli(dir.path(), {"dataset", "info", data.string(), "--json"});
    ASSERT_EQ(info.code, 0) << info.err;
    auto json = nlohmann::json::parse(info.out);
    EXPECT_EQ(json["views"], 4);
    EXPECT_EQ(json["instances"], 4);
    EXPECT_EQ(json["has_instances"], true);
    EXPECT_EQ(json["points"]["min"], 2138);  // ball_2_2_30: its valid depth pixels
    EXPECT_EQ(json["points"]["max"], 6726);  // spray_1_1_2
    EXPECT_TRUE(json["skipped_views"].empty());

    const fs::path csv = dir / "features.csv";
    Result features =
        RunCli(dir.path(), {"features", (data / "ball/ball_1/ball_1_1_2_depthcrop.png").string(),
                            "--out", csv.string()});
    EXPECT_EQ(features.code, 0) << features.err;
    EXPECT_GT(Slurp(csv).size(), 1000u);  // a header and one spin image per keypoint

    // A bad view (a copy of ball_1_1_2 as another object), its loc file malformed.
    fs::create_directories(data / "ball/ball_9");
    for (const char* suffix : {"_depthcrop.png", "_crop.png"}) {
        fs::copy_file(data / "ball/ball_1" / (std::string("ball_1_1_2") + suffix),
                      data / "ball/ball_9" / (std::string("ball_9_1_1") + suffix));
    }
    std::ofstream(data / "ball/ball_9/ball_9_1_1_loc.txt") << "290;292";
    info = RunCli(dir.path(), {"dataset", "info", data.string()});
    EXPECT_EQ(info.code, 1);
    EXPECT_NE(info.err.find("ball_9_1_1_loc.txt: expected 'x,y'"), std::string::npos) << info.err;
    EXPECT_NE(info.err.find("1 of 5 views"), std::string::npos) << info.err;
    EXPECT_NE(info.err.find("--skip-bad-views"), std::string::npos) << info.err;
    EXPECT_EQ(info.err.find('\n'), info.err.size() - 1) << info.err;  // one line

    info = RunCli(dir.path(), {"dataset", "info", data.string(), "--json", "--skip-bad-views"});
    ASSERT_EQ(info.code, 0) << info.err;
    json = nlohmann::json::parse(info.out);
    EXPECT_EQ(json["views"], 4);
    ASSERT_EQ(json["skipped_views"].size(), 1u);
    EXPECT_EQ(json["skipped_views"][0]["view"], "ball/ball_9/ball_9_1_1_depthcrop.png");
    EXPECT_NE(info.err.find("oe3d: skipping ball/ball_9/ball_9_1_1_depthcrop.png: "),
              std::string::npos)
        << info.err;
}

}  // namespace
}  // namespace oe3d
