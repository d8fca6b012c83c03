// Tests of dataset scanning: restaurant20 (instances from instances.tsv), a synthetic
// Washington RGB-D layout, the view list of --pool, natural order and every bad layout.
#include "oe3d/io/dataset.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

#include "oe3d/core/error.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

void Touch(const fs::path& path, const std::string& text = "") {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
}

std::vector<std::string> Relatives(const Dataset& dataset) {
    std::vector<std::string> out;
    for (const auto& view : dataset.views) out.push_back(view.relative);
    return out;
}

TEST(NaturalOrder, ComparesDigitRunsByValue) {
    EXPECT_TRUE(NaturalLess("bowl_2", "bowl_10"));
    EXPECT_FALSE(NaturalLess("bowl_10", "bowl_2"));
    EXPECT_TRUE(NaturalLess("bowl_2.pcd", "bowl_10.pcd"));
    EXPECT_TRUE(NaturalLess("a", "a1"));
    EXPECT_TRUE(NaturalLess("a1b", "a1c"));
    EXPECT_TRUE(NaturalLess("a9", "a09") != NaturalLess("a09", "a9"));  // still a strict order
    EXPECT_FALSE(NaturalLess("x", "x"));
    EXPECT_TRUE(NaturalLess("apple_1_1_12", "apple_1_2_1"));
    EXPECT_TRUE(NaturalLess("cup/cup_99.pcd", "cup/cup_100.pcd"));
}

TEST(Dataset, Restaurant20FromInstancesTsv) {
    const Dataset dataset = LoadDataset(OE3D_DATA_OR_SKIP("restaurant20"));
    ASSERT_EQ(dataset.categories.size(), 20u);
    EXPECT_EQ(dataset.categories.front(), "bowl");
    EXPECT_EQ(dataset.categories.back(), "yogurt");
    ASSERT_EQ(dataset.views.size(), 1200u);
    EXPECT_TRUE(dataset.has_instances());
    std::map<int, std::set<std::string>> instances;
    std::map<int, int> views;
    for (const auto& view : dataset.views) {
        instances[view.category].insert(view.instance);
        ++views[view.category];
        EXPECT_TRUE(fs::exists(view.path));
        EXPECT_EQ(view.relative.substr(0, view.relative.find('/')),
                  dataset.categories[static_cast<std::size_t>(view.category)]);
    }
    for (int c = 0; c < 20; ++c) {
        EXPECT_EQ(views[c], 60) << c;
        EXPECT_EQ(instances[c].size(), 5u) << c;
    }
    // Natural order within a category, and the instance is i % 5.
    EXPECT_EQ(dataset.views[0].relative, "bowl/bowl_0.pcd");
    EXPECT_EQ(dataset.views[2].relative, "bowl/bowl_2.pcd");
    EXPECT_EQ(dataset.views[10].relative, "bowl/bowl_10.pcd");
    EXPECT_EQ(dataset.views[7].instance, dataset.views[2].instance);
    EXPECT_NE(dataset.views[7].instance, dataset.views[3].instance);
}

TEST(Dataset, WashingtonLayoutTakesInstancesFromSecondLevelFolders) {
    TempDir dir;
    for (const char* view : {"apple/apple_1/apple_1_1_10.pcd", "apple/apple_1/apple_1_1_2.pcd",
                             "apple/apple_2/apple_2_1_1.PCD", "banana/banana_1/banana_1_1_1.pcd",
                             "banana/banana_1/nested/banana_1_4_1.ply", "banana/banana_1/notes.txt",
                             "banana/.hidden/x_1.pcd", "banana/banana_1/.x.pcd", "stray.pcd"}) {
        Touch(dir / view);
    }
    const Dataset dataset = LoadDataset(dir.path());
    EXPECT_EQ(dataset.categories, (std::vector<std::string>{"apple", "banana"}));
    EXPECT_EQ(Relatives(dataset),
              (std::vector<std::string>{
                  "apple/apple_1/apple_1_1_2.pcd", "apple/apple_1/apple_1_1_10.pcd",
                  "apple/apple_2/apple_2_1_1.PCD", "banana/banana_1/banana_1_1_1.pcd",
                  "banana/banana_1/nested/banana_1_4_1.ply"}));
    EXPECT_TRUE(dataset.has_instances());
    EXPECT_EQ(dataset.views[2].instance, "apple_2");
    EXPECT_EQ(dataset.views[4].instance, "banana_1");
    EXPECT_EQ(dataset.views[4].category, 1);
    EXPECT_EQ(dataset.views[0].path, fs::absolute(dir.path()) / "apple/apple_1/apple_1_1_2.pcd");
}

TEST(Dataset, FlatLayoutHasNoInstances) {
    TempDir dir;
    Touch(dir / "cup" / "cup_1.pcd");
    Touch(dir / "cup" / "deep" / "cup_2.pcd");
    const Dataset dataset = LoadDataset(dir.path());
    ASSERT_EQ(dataset.views.size(), 2u);
    EXPECT_EQ(dataset.views[0].instance, "");
    EXPECT_EQ(dataset.views[1].instance, "deep");
    EXPECT_FALSE(dataset.has_instances());  // not every view has one
}

TEST(Dataset, InstancesTsvOverridesFolders) {
    TempDir dir;
    Touch(dir / "cup" / "a" / "cup_1.pcd");
    Touch(dir / "cup" / "a" / "cup_2.pcd");
    Touch(dir / "instances.tsv",
          "# comment\nview\tinstance\ncup/a/cup_1.pcd\tred\r\n\n"
          "./cup/a/cup_2.pcd\tblue\n");
    const Dataset dataset = LoadDataset(dir.path());
    EXPECT_EQ(dataset.views[0].instance, "red");
    EXPECT_EQ(dataset.views[1].instance, "blue");
}

void ExpectInvalidInput(const fs::path& root, const std::string& fragment) {
    try {
        LoadDataset(root);
        ADD_FAILURE() << "no error; expected: " << fragment;
    } catch (const InvalidInput& error) {
        EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
    }
}

TEST(DatasetBadInput, MissingEmptyAndMalformed) {
    TempDir dir;
    EXPECT_THROW(LoadDataset(dir / "absent"), IoError);
    Touch(dir / "file.pcd");
    EXPECT_THROW(LoadDataset(dir / "file.pcd"), IoError);  // not a folder
    ExpectInvalidInput(dir.path(), "empty dataset");       // only a file in the root
    Touch(dir / "cup" / "cup_1.pcd");
    Touch(dir / "cup" / "cup_2.pcd");
    Touch(dir / "instances.tsv", "cup/cup_1.pcd\tred\ncup/cup_2.pcd red\n");
    ExpectInvalidInput(dir.path(), "instances.tsv line 2: expected 'view<TAB>instance'");
    Touch(dir / "instances.tsv", "cup/cup_1.pcd\tred\tx\n");
    ExpectInvalidInput(dir.path(), "line 1: expected");
    Touch(dir / "instances.tsv", "cup/cup_1.pcd\t\n");
    ExpectInvalidInput(dir.path(), "line 1: empty view or instance");
    Touch(dir / "instances.tsv", "cup/cup_1.pcd\tred\ncup/cup_1.pcd\tblue\n");
    ExpectInvalidInput(dir.path(), "line 2: view cup/cup_1.pcd listed twice");
    Touch(dir / "instances.tsv", "cup/cup_1.pcd\tred\ncup/cup_2.pcd\tred\ncup/cup_3.pcd\tred\n");
    ExpectInvalidInput(dir.path(), "view cup/cup_3.pcd does not exist");
    Touch(dir / "instances.tsv", "cup/cup_1.pcd\tred\n");
    ExpectInvalidInput(dir.path(), "does not list view cup/cup_2.pcd");
}

TEST(ViewList, ReadsViewsRelativeToTheListInListOrder) {
    TempDir dir;
    Touch(dir / "set" / "mug" / "m1" / "mug_3.pcd");
    Touch(dir / "set" / "cup" / "c1" / "cup_1.ply");
    Touch(dir / "set" / "pool.txt", "# the pool\nmug/m1/mug_3.pcd\n\n  cup/c1/cup_1.ply  \n");
    const Dataset dataset = LoadViewList(dir / "set" / "pool.txt");
    EXPECT_EQ(Relatives(dataset),
              (std::vector<std::string>{"mug/m1/mug_3.pcd", "cup/c1/cup_1.ply"}));
    EXPECT_EQ(dataset.categories, (std::vector<std::string>{"cup", "mug"}));
    EXPECT_EQ(dataset.views[0].category, 1);
    EXPECT_EQ(dataset.views[0].instance, "m1");
    EXPECT_TRUE(fs::exists(dataset.views[1].path));
    Touch(dir / "set" / "instances.tsv", "mug/m1/mug_3.pcd\tA\ncup/c1/cup_1.ply\tB\nx/y.pcd\tC\n");
    EXPECT_EQ(LoadViewList(dir / "set" / "pool.txt").views[1].instance, "B");
}

TEST(ViewList, BadLists) {
    TempDir dir;
    Touch(dir / "cup" / "cup_1.pcd");
    auto expect = [&](const std::string& text, const std::string& fragment) {
        Touch(dir / "list.txt", text);
        try {
            LoadViewList(dir / "list.txt");
            ADD_FAILURE() << "no error; expected: " << fragment;
        } catch (const InvalidInput& error) {
            EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
        }
    };
    EXPECT_THROW(LoadViewList(dir / "absent.txt"), IoError);
    // A view given where a list belongs (`--pool view.pcd`) is named as such, not parsed.
    try {
        LoadViewList(dir / "cup" / "cup_1.pcd");
        ADD_FAILURE() << "no error for a view given as a list";
    } catch (const InvalidInput& error) {
        EXPECT_NE(std::string(error.what()).find("cup_1.pcd: a single view, not a view list"),
                  std::string::npos)
            << error.what();
    }
    expect("# nothing\n\n", "lists no views");
    expect("cup/cup_2.pcd\n", "line 1: view cup/cup_2.pcd does not exist");
    expect("cup/cup_1.pcd\ncup/../cup/cup_1.pcd\n",
           "line 2: view cup/../cup/cup_1.pcd listed twice");
    expect("cup_1.pcd\n", "not inside a category folder");
    expect("../elsewhere/a.pcd\n", "outside the list's folder");
    expect("cup/notes.txt\n", "is not a .pcd, .ply or _depthcrop.png file");
    expect("cup/cup_1_crop.png\n", "is not a .pcd, .ply or _depthcrop.png file");
    Touch(dir / "instances.tsv", "cup/other.pcd\tA\n");
    expect("cup/cup_1.pcd\n", "does not list view cup/cup_1.pcd");
}

}  // namespace
}  // namespace oe3d::io
