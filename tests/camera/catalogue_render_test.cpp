// Tests of the catalogue render: the selection of categories and views, the distance rule,
// and renders of real models of Debian's sweethome3d-furniture (SKIPPED when the package is
// absent, failing with OE3D_REQUIRE_DATA=1): the layout, the same bytes for the same seed
// whatever the thread count and the other categories, and the output folder's guards.
#include "oe3d/camera/catalogue_render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/io/dataset.h"
#include "oe3d/io/pcd.h"
#include "test_data.h"

namespace oe3d::camera {
namespace {

namespace fs = std::filesystem;
using io::CatalogueEntry;
using io::SizeClass;
using testing::TempDir;

#define FURNITURE_DIR_OR_SKIP()                                                             \
    __extension__({                                                                         \
        const fs::path dir_ = io::kDefaultFurnitureDir;                                     \
        if (!fs::exists(dir_ / "Scopia.sh3f")) {                                            \
            if (::oe3d::testing::DataRequired()) {                                          \
                GTEST_FAIL() << "OE3D_REQUIRE_DATA=1 but the package is missing: " << dir_; \
            }                                                                               \
            GTEST_SKIP() << "sweethome3d-furniture not installed: " << dir_.string();       \
        }                                                                                   \
        dir_;                                                                               \
    })

CatalogueEntry Row(std::string catalogue, std::string model, std::string category,
                   SizeClass size_class = SizeClass::kTableTop) {
    return {std::move(catalogue), std::move(model), std::move(category), size_class, "", ""};
}

// Real models: three cups, three bottles, three chairs.
std::vector<CatalogueEntry> SmallTable() {
    return {Row("Scopia", "cup", "cup"),
            Row("KatorLegaz", "coffee-mug", "cup"),
            Row("BlendSwap-CC-0", "caffe_final", "cup"),
            Row("BlendSwap-CC-BY", "beer_bottle", "bottle"),
            Row("Scopia", "wine_bottle", "bottle"),
            Row("KatorLegaz", "red-wine-bottle-01", "bottle"),
            Row("Scopia", "chair", "chair", SizeClass::kFurniture),
            Row("KatorLegaz", "dining-chair", "chair", SizeClass::kFurniture),
            Row("BlendSwap-CC-0", "chair2", "chair", SizeClass::kFurniture)};
}

std::string Bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every file under `root` (relative path -> bytes).
std::map<std::string, std::string> Files(const fs::path& root) {
    std::map<std::string, std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
        if (entry.is_regular_file()) {
            files[fs::relative(entry.path(), root).generic_string()] = Bytes(entry.path());
        }
    }
    return files;
}

CatalogueRenderParams TwoViews() {
    CatalogueRenderParams params;
    params.views_per_model = 2;
    params.seed = 7;
    return params;
}

// ---------------------------------------------------------------------------------------------
// Selection and distances.

TEST(SelectCatalogue, DerivesViewsAndFiltersCategories) {
    auto table = SmallTable();
    table.push_back(Row("Scopia", "only", "lonely"));
    CatalogueRenderParams params;
    params.views_per_category = 10;
    const auto selection = SelectCatalogue(table, params);
    ASSERT_EQ(selection.categories.size(), 3u);  // natural order; "lonely" has one model
    EXPECT_EQ(selection.categories[0].name, "bottle");
    EXPECT_EQ(selection.categories[1].name, "chair");
    EXPECT_EQ(selection.categories[2].name, "cup");
    EXPECT_EQ(selection.categories[0].views_per_model, 4);  // ceil(10 / 3)
    EXPECT_EQ(selection.left_out, std::vector<std::string>{"lonely"});
    EXPECT_EQ(selection.models(), 9u);
    EXPECT_EQ(selection.views(), 36u);
    EXPECT_EQ(selection.categories[2].models[1].model, "coffee-mug");  // table order kept

    params.views_per_category = 0;
    params.views_per_model = 5;
    params.size_class = SizeClass::kFurniture;
    const auto furniture = SelectCatalogue(table, params);
    ASSERT_EQ(furniture.categories.size(), 1u);
    EXPECT_EQ(furniture.categories[0].name, "chair");
    EXPECT_EQ(furniture.categories[0].views_per_model, 5);

    params.size_class.reset();
    params.categories = {"cup"};
    EXPECT_EQ(SelectCatalogue(table, params).categories.size(), 1u);
}

TEST(SelectCatalogue, RefusesWhatCannotBeRendered) {
    const auto table = SmallTable();
    CatalogueRenderParams params;
    EXPECT_THROW(SelectCatalogue(table, params), InvalidArgument);  // no views set
    params.views_per_model = 2;
    params.categories = {"teapot"};
    EXPECT_THROW(SelectCatalogue(table, params), InvalidArgument);  // not in the table
    params.categories = {"chair"};
    params.size_class = SizeClass::kTableTop;
    EXPECT_THROW(SelectCatalogue(table, params), InvalidArgument);  // of the other class
    params.size_class.reset();
    params.min_models = 4;
    EXPECT_THROW(SelectCatalogue(table, params), InvalidArgument);  // named, too few models
    params.categories.clear();
    EXPECT_THROW(SelectCatalogue(table, params), InvalidArgument);  // nothing left
    params.min_models = 0;
    EXPECT_THROW(SelectCatalogue(table, params), InvalidArgument);
}

io::TriangleMesh Box(float x, float y, float z) {
    io::TriangleMesh mesh;
    mesh.vertices = {{-x / 2, -y / 2, 0}, {x / 2, -y / 2, 0},  {x / 2, y / 2, 0},
                     {-x / 2, y / 2, 0},  {-x / 2, -y / 2, z}, {x / 2, -y / 2, z},
                     {x / 2, y / 2, z},   {-x / 2, y / 2, z}};
    mesh.faces = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                  {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    return mesh;
}

TEST(ModelViewpointRange, FitsTheBoundingSphereInTheFrame) {
    CatalogueRenderParams params;
    // A cup: the Kinect's range.
    auto range = ModelViewpointRange(Box(0.08f, 0.08f, 0.1f), SizeClass::kTableTop, params);
    EXPECT_DOUBLE_EQ(range.min_distance, 0.6);
    EXPECT_DOUBLE_EQ(range.max_distance, 1.5);
    EXPECT_DOUBLE_EQ(range.min_elevation_deg, 15.0);

    // A 2 x 1 x 0.8 m sofa: the sphere of radius |(2, 1, 0.8)| / 2 fits the vertical field of
    // view (240 / 570.3 on either side of the centre) with a 5% margin.
    const double radius = 0.5 * std::sqrt(4.0 + 1.0 + 0.64);
    const double fit = 1.05 * radius / std::sin(std::atan(240.0 / 570.3));
    range = ModelViewpointRange(Box(2.0f, 1.0f, 0.8f), SizeClass::kFurniture, params);
    EXPECT_NEAR(range.min_distance, fit, 1e-6);
    EXPECT_NEAR(range.max_distance, 1.25 * fit, 1e-6);
    EXPECT_DOUBLE_EQ(range.min_elevation_deg, 10.0);
    EXPECT_DOUBLE_EQ(range.max_elevation_deg, 45.0);
    // At that distance the sphere's silhouette, seen from its centre's ray, spans at most
    // the frame's height.
    const double half_angle = std::asin(radius / range.min_distance);
    EXPECT_LE(570.3 * std::tan(half_angle), 240.0);

    // A table-top object too large for 0.6 m is moved back the same way.
    range = ModelViewpointRange(Box(1.0f, 0.3f, 0.7f), SizeClass::kTableTop, params);
    EXPECT_GT(range.min_distance, 0.6);
    EXPECT_GE(range.max_distance, range.min_distance);
}

// ---------------------------------------------------------------------------------------------
// Renders of real models.

TEST(RenderCatalogue, WritesObjectFoldersManifestAndAttribution) {
    const fs::path dir = FURNITURE_DIR_OR_SKIP();
    TempDir temp;
    auto params = TwoViews();
    params.max_points = 500;
    const auto selection = SelectCatalogue(SmallTable(), params);
    const auto out = temp / "views";
    const auto summary = RenderCatalogue(selection, dir, out, params, "oe3d catalogue render x");
    EXPECT_EQ(summary.categories, 3u);
    EXPECT_EQ(summary.objects, 9u);
    EXPECT_EQ(summary.views, 18u);
    EXPECT_LE(summary.points, 18u * 500u);

    const io::Dataset dataset = io::LoadDataset(out);
    EXPECT_EQ(dataset.categories, (std::vector<std::string>{"bottle", "chair", "cup"}));
    ASSERT_EQ(dataset.views.size(), 18u);
    ASSERT_TRUE(dataset.has_instances());
    std::set<std::string> instances;
    for (const auto& view : dataset.views) instances.insert(view.instance);
    EXPECT_EQ(instances.size(), 9u);
    EXPECT_EQ(dataset.views[0].relative, "bottle/bottle_1/bottle_1_1.pcd");
    EXPECT_EQ(dataset.views[0].instance, "bottle_1");

    const io::PointCloud cloud = io::LoadPcd(out / "cup/cup_2/cup_2_1.pcd");
    EXPECT_GE(cloud.size(), static_cast<std::size_t>(params.min_view_points));
    EXPECT_LE(cloud.size(), 500u);
    EXPECT_FALSE(cloud.organized());
    EXPECT_TRUE(cloud.has_colour());
    // The sensor sits where the manifest says, at a Kinect's distance from the cup.
    const float distance = cloud.sensor_origin.cast<float>().norm();
    EXPECT_GT(distance, 0.55f);
    EXPECT_LT(distance, 1.6f);

    const std::string manifest = Bytes(out / "manifest.tsv");
    EXPECT_EQ(manifest.rfind("view\tcatalogue\tmodel\tcategory\tsize_class\tobject\t", 0), 0u);
    EXPECT_NE(manifest.find("cup/cup_2/cup_2_1.pcd\tKatorLegaz\tcoffee-mug\tcup\ttable-top\t"
                            "cup_2\t"),
              std::string::npos);
    EXPECT_EQ(std::count(manifest.begin(), manifest.end(), '\n'), 19);

    const std::string readme = Bytes(out / "README.md");
    EXPECT_NE(readme.find("oe3d catalogue render x"), std::string::npos);
    // The CC-BY attribution: the model, its creator, its catalogue and licence.
    EXPECT_NE(readme.find("| bottle/bottle_1 | beer_bottle | Beer bottle | Poifox | "
                          "BlendSwap-CC-BY.sh3f | Creative Commons Attribution 3.0 license |"),
              std::string::npos)
        << readme;
    // Nothing is left beside the output.
    EXPECT_EQ(std::distance(fs::directory_iterator(temp.path()), fs::directory_iterator()), 1);
}

TEST(RenderCatalogue, SameSeedSameBytesWhateverTheThreadsAndTheOtherCategories) {
    const fs::path dir = FURNITURE_DIR_OR_SKIP();
    TempDir temp;
    auto params = TwoViews();
    params.max_points = 500;  // the seeded subset too
    params.categories = {"cup"};
    params.threads = 1;
    RenderCatalogue(SelectCatalogue(SmallTable(), params), dir, temp / "a", params, "same");
    params.threads = 2;
    RenderCatalogue(SelectCatalogue(SmallTable(), params), dir, temp / "b", params, "same");
    const auto a = Files(temp / "a");
    EXPECT_EQ(a.size(), 3u * 2u + 2u);
    EXPECT_TRUE(a == Files(temp / "b")) << "the renders at 1 and 2 threads differ";

    // The cups come out the same when the bottles are rendered beside them.
    params.categories = {"cup", "bottle"};
    RenderCatalogue(SelectCatalogue(SmallTable(), params), dir, temp / "c", params, "same");
    const auto c = Files(temp / "c");
    for (const auto& [name, bytes] : a) {
        if (name.rfind("cup/", 0) == 0) {
            EXPECT_TRUE(c.at(name) == bytes) << name << " differs";
        }
    }

    // Another seed, other views.
    params.categories = {"cup"};
    params.seed = 8;
    RenderCatalogue(SelectCatalogue(SmallTable(), params), dir, temp / "d", params, "same");
    const auto d = Files(temp / "d");
    EXPECT_TRUE(d.at("cup/cup_1/cup_1_1.pcd") != a.at("cup/cup_1/cup_1_1.pcd"));
}

TEST(RenderCatalogue, RefusesANonEmptyFolderAndReplacesOnlyAnEarlierRender) {
    const fs::path dir = FURNITURE_DIR_OR_SKIP();
    TempDir temp;
    auto params = TwoViews();
    params.views_per_model = 1;
    params.categories = {"bottle"};
    const auto selection = SelectCatalogue(SmallTable(), params);

    const auto other = temp / "other";
    fs::create_directories(other);
    std::ofstream(other / "notes.txt") << "mine\n";
    EXPECT_THROW(RenderCatalogue(selection, dir, other, params), IoError);
    params.replace = true;
    EXPECT_THROW(RenderCatalogue(selection, dir, other, params), IoError);  // not a render
    EXPECT_EQ(Bytes(other / "notes.txt"), "mine\n");

    const auto empty = temp / "empty";
    fs::create_directories(empty);
    params.replace = false;
    RenderCatalogue(selection, dir, empty, params);
    EXPECT_TRUE(fs::exists(empty / "manifest.tsv"));
    EXPECT_THROW(RenderCatalogue(selection, dir, empty, params), IoError);
    params.replace = true;
    params.views_per_model = 2;
    RenderCatalogue(SelectCatalogue(SmallTable(), params), dir, empty, params);
    EXPECT_TRUE(fs::exists(empty / "bottle/bottle_1/bottle_1_2.pcd"));
}

TEST(RenderCatalogue, AModelThatDoesNotLoadLeavesNothingBehind) {
    const fs::path dir = FURNITURE_DIR_OR_SKIP();
    TempDir temp;
    auto table = SmallTable();
    // Its MTL names a texture the archive does not hold.
    table.push_back(Row("Scopia", "kitchen_stool", "cup"));
    auto params = TwoViews();
    params.categories = {"cup"};
    const auto out = temp / "views";
    try {
        RenderCatalogue(SelectCatalogue(table, params), dir, out, params);
        FAIL() << "expected a FormatError";
    } catch (const FormatError& error) {
        EXPECT_NE(std::string(error.what()).find("Scopia.sh3f"), std::string::npos);
        EXPECT_NE(std::string(error.what()).find("kitchen_stool"), std::string::npos);
    }
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(fs::is_empty(temp.path()));

    table.back().model = "no-such-model";
    EXPECT_THROW(RenderCatalogue(SelectCatalogue(table, params), dir, out, params), FormatError);
    EXPECT_THROW(
        RenderCatalogue(SelectCatalogue(SmallTable(), params), temp / "nowhere", out, params),
        IoError);
    EXPECT_TRUE(fs::is_empty(temp.path()));
}

}  // namespace
}  // namespace oe3d::camera
