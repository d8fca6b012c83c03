#include "oe3d/server/request.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/io/pcd.h"
#include "test_data.h"

namespace oe3d::server {
namespace {

TEST(ParseObjectRequest, TakesSceneObjectAndCategory) {
    const Limits limits;
    const auto r =
        ParseObjectRequest(R"({"scene": "learn0.pcd", "object": 2, "category": "mug"})", limits);
    EXPECT_EQ(r.scene, "learn0.pcd");
    EXPECT_EQ(r.object, 2);
    EXPECT_EQ(r.category, "mug");
    const auto utf8 = ParseObjectRequest(
        R"({"category": "tasse \u00e0 caf\u00e9", "object": 0, "scene": "a.PLY"})", limits);
    EXPECT_EQ(utf8.category, "tasse \xc3\xa0 caf\xc3\xa9");
}

TEST(ParseObjectRequest, RefusesWhatIsNotExactlyThat) {
    const Limits limits;
    for (const char* bad : {
             "",
             "null",
             "[]",
             "\"x\"",
             "{",
             R"({"scene": "a.pcd", "object": 1})",
             R"({"scene": "a.pcd", "object": 1, "category": "mug", "extra": 1})",
             R"({"scene": "a.pcd", "object": 1, "categroy": "mug"})",
             R"({"scene": "a.pcd", "object": "1", "category": "mug"})",
             R"({"scene": "a.pcd", "object": 1.5, "category": "mug"})",
             R"({"scene": "a.pcd", "object": -1, "category": "mug"})",
             R"({"scene": "a.pcd", "object": 100001, "category": "mug"})",
             R"({"scene": "a.pcd", "object": 18446744073709551615, "category": "mug"})",
             R"({"scene": "a.pcd", "object": 1, "category": "unknown"})",
             R"({"scene": "a.pcd", "object": 1, "category": ""})",
             R"({"scene": "a.pcd", "object": 1, "category": " mug"})",
             R"({"scene": "a.pcd", "object": 1, "category": "m\nug"})",
             R"({"scene": "a.pcd", "object": 1, "category": 7})",
             R"({"scene": "../a.pcd", "object": 1, "category": "mug"})",
             R"({"scene": "dir/a.pcd", "object": 1, "category": "mug"})",
             R"({"scene": "a.txt", "object": 1, "category": "mug"})",
             "{\"scene\": \"a.pcd\", \"object\": 1, \"category\": \"\xff\xfe\"}",
         }) {
        SCOPED_TRACE(bad);
        EXPECT_THROW(ParseObjectRequest(bad, limits), InvalidArgument);
    }
    Limits small;
    small.max_body_bytes = 10;
    EXPECT_THROW(ParseObjectRequest(R"({"scene": "a.pcd", "object": 1, "category": "mug"})", small),
                 InvalidArgument);
}

TEST(ParseObjectRequest, ErrorsAreOneLine) {
    try {
        ParseObjectRequest("{\"sc\\nene\": 1}", Limits{});
        FAIL() << "no error";
    } catch (const InvalidArgument& error) {
        EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos) << error.what();
    }
}

TEST(CheckNames, CategoryAndScene) {
    const Limits limits;
    EXPECT_EQ(CheckCategoryName("coffee mug", limits), "coffee mug");
    EXPECT_THROW(CheckCategoryName(std::string(201, 'a'), limits), InvalidArgument);
    EXPECT_THROW(CheckCategoryName("\xc0\x80", limits), InvalidArgument);      // overlong NUL
    EXPECT_THROW(CheckCategoryName("\xed\xa0\x80", limits), InvalidArgument);  // surrogate
    EXPECT_THROW(CheckCategoryName("tab\there", limits), InvalidArgument);
    EXPECT_EQ(CheckSceneName("learn_0-a+b.pcd", limits), "learn_0-a+b.pcd");
    for (const char* bad : {"", ".pcd", ".hidden.pcd", "a b.pcd", "a/b.pcd", "..", "a.pcd.txt",
                            "a\\b.pcd", "%2e%2e.pcd"}) {
        SCOPED_TRACE(bad);
        EXPECT_THROW(CheckSceneName(bad, limits), InvalidArgument);
    }
    EXPECT_THROW(ParseRenameRequest(R"({"from": "a", "to": "a"})", limits), InvalidArgument);
    EXPECT_EQ(ParseRenameRequest(R"({"from": "a", "to": "b"})", limits).to, "b");
    EXPECT_EQ(ParseForgetRequest(R"({"category": "a"})", limits), "a");
    EXPECT_THROW(ParseForgetRequest(R"({"category": "a", "x": 1})", limits), InvalidArgument);
}

std::vector<std::uint8_t> Bytes(const std::string& text) {
    return std::vector<std::uint8_t>(text.begin(), text.end());
}

TEST(ParseUpload, RefusesBadFilesAndLimits) {
    const Limits limits;
    EXPECT_THROW(ParseUpload({}, "a.pcd", limits), InvalidArgument);
    EXPECT_THROW(ParseUpload(Bytes("not a cloud"), "a.pcd", limits), InvalidArgument);
    EXPECT_THROW(ParseUpload(Bytes("ply\nformat"), "a.ply", limits), InvalidArgument);
    EXPECT_THROW(ParseUpload(Bytes("x"), "a.obj", limits), InvalidArgument);
    const std::string header =
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2000000\n"
        "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2000000\nDATA ascii\n0 0 0\n";
    try {
        ParseUpload(Bytes(header), "big.pcd", limits);
        FAIL() << "no error";
    } catch (const InvalidArgument& error) {
        EXPECT_NE(std::string(error.what()).find("declares 2000000 points"), std::string::npos)
            << error.what();
    }
    const std::string nan_only =
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
        "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\nnan nan nan\n";
    EXPECT_THROW(ParseUpload(Bytes(nan_only), "nan.pcd", limits), InvalidArgument);
}

TEST(ParseUpload, ReadsARealScene) {
    const auto path = OE3D_DATA_OR_SKIP("fixtures/scenes/mosd_test43.pcd");
    std::ifstream in(path, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    const io::PointCloud expected = io::LoadPcd(path);
    const io::PointCloud cloud = ParseUpload(bytes, "mosd_test43.pcd", Limits{});
    EXPECT_EQ(cloud.size(), expected.size());
    Limits few;
    few.max_points = expected.size() - 1;
    EXPECT_THROW(ParseUpload(bytes, "mosd_test43.pcd", few), InvalidArgument);
    Limits small;
    small.max_upload_bytes = bytes.size() - 1;
    EXPECT_THROW(ParseUpload(bytes, "mosd_test43.pcd", small), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::server
