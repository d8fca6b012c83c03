// Tests of the Sweet Home 3D catalogue reader: Java properties on small strings, archives made
// here with libzip (a tiny OBJ with its MTL and texture, corrupt and incomplete archives), the
// placement of a model, the catalogue table's format, and the committed table against Debian's
// sweethome3d-furniture package (SKIPPED when the package is absent, failing with
// OE3D_REQUIRE_DATA=1).
#include "oe3d/io/furniture_catalog.h"

#include <gtest/gtest.h>
#include <zip.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "png_writer.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// The package, or SKIPPED naming the path (a failure with OE3D_REQUIRE_DATA=1).
#define FURNITURE_DIR_OR_SKIP()                                                             \
    __extension__({                                                                         \
        const fs::path dir_ = kDefaultFurnitureDir;                                         \
        if (!fs::exists(dir_ / "Scopia.sh3f")) {                                            \
            if (::oe3d::testing::DataRequired()) {                                          \
                GTEST_FAIL() << "OE3D_REQUIRE_DATA=1 but the package is missing: " << dir_; \
            }                                                                               \
            GTEST_SKIP() << "sweethome3d-furniture not installed: " << dir_.string();       \
        }                                                                                   \
        dir_;                                                                               \
    })

// Writes a zip with the given entries (name -> bytes) using libzip.
void WriteZip(const fs::path& path, const std::map<std::string, std::string>& entries) {
    int error = 0;
    zip_t* zip = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
    ASSERT_NE(zip, nullptr) << "zip_open " << error;
    // libzip reads the sources when the archive is closed: keep the bytes alive until then.
    std::vector<std::string> keep;
    keep.reserve(entries.size());
    for (const auto& [name, bytes] : entries) {
        keep.push_back(bytes);
        zip_source_t* source = zip_source_buffer(zip, keep.back().data(), keep.back().size(), 0);
        ASSERT_NE(source, nullptr);
        ASSERT_GE(zip_file_add(zip, name.c_str(), source, ZIP_FL_ENC_UTF_8), 0);
    }
    ASSERT_EQ(zip_close(zip), 0);
}

std::string Bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteText(const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

const std::string kCubeObj =
    "mtllib cube.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 2\nv 1 0 2\nv 1 1 2\nv 0 1 2\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "usemtl red\n"
    "f 1 2 3 4\nf 5 6 7 8\n"
    "usemtl textured\n"
    "f 1/1 2/2 6/3 5/4\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
const std::string kCubeMtl =
    "newmtl red\nKd 1 0 0\n"
    "newmtl textured\nKd 1 1 1\nmap_Kd C:\\Users\\modeller\\textures\\green.png\n";

std::string GreenPng() {
    const std::vector<std::uint16_t> rgb = {0, 200, 0, 0, 200, 0, 0, 200, 0, 0, 200, 0};
    const auto png = testing::EncodePng(2, 2, 3, 8, rgb);
    return std::string(png.begin(), png.end());
}

std::string CubeCatalogue(const std::string& model_line) {
    return "# a test catalogue\n"
           "name=Test catalogue\n"
           "license=Creative Commons Attribution 3.0 license  \\u00a9 Somebody\n"
           "id#1=Test#cube\n"
           "name#1=Cube\n"
           "category#1=Miscellaneous\n"
           "creator#1=Caf\\u00e9 Modeller\n"
           "icon#1=/models/cube.png\n" +
           model_line +
           "width#1=10\n"
           "depth#1=20\n"
           "height#1=30\n"
           "modelRotation#1=1 0 0 0 0 1 0 -1 0\n";
}

std::map<std::string, std::string> CubeEntries(const std::string& model_line) {
    return {{"PluginFurnitureCatalog.properties", CubeCatalogue(model_line)},
            {"models/cube/cube.obj", kCubeObj},
            {"models/cube/cube.mtl", kCubeMtl},
            {"models/cube/green.png", GreenPng()},
            {"models/cube/LICENSE.txt", "by Somebody\n"}};
}

// ---------------------------------------------------------------------------------------------
// Java properties.

TEST(JavaProperties, SeparatorsCommentsAndBlanks) {
    const auto props = ParseJavaProperties(
        "# comment\n"
        "! also a comment\n"
        "\n"
        "   \t\n"
        "a=1\n"
        "b = two words \n"
        "c:3\n"
        "d 4\n"
        "e\t =  5\n"
        "f\n"
        "  g=indented key\n"
        "h==x\n",
        "test");
    EXPECT_EQ(props.at("a"), "1");
    EXPECT_EQ(props.at("b"), "two words ");  // trailing blanks belong to the value
    EXPECT_EQ(props.at("c"), "3");
    EXPECT_EQ(props.at("d"), "4");
    EXPECT_EQ(props.at("e"), "5");
    EXPECT_EQ(props.at("f"), "");
    EXPECT_EQ(props.at("g"), "indented key");
    EXPECT_EQ(props.at("h"), "=x");  // only the first separator separates
    EXPECT_EQ(props.size(), 8u);
}

TEST(JavaProperties, Escapes) {
    const auto props = ParseJavaProperties(
        "name#269=Bill 10\\u20ac\n"
        "tab=a\\tb\\nc\\rd\\fe\n"
        "other=\\q\\=\\:\\#\\\\\n"
        "key\\ with\\=sep=value\n"
        "pair=\\uD83D\\uDE00\n"
        "lone=\\uD83Dx\n"
        "upper=\\u00C9\\u00e9\n",
        "test");
    EXPECT_EQ(props.at("name#269"), "Bill 10\xE2\x82\xAC");
    EXPECT_EQ(props.at("tab"), "a\tb\nc\rd\fe");
    EXPECT_EQ(props.at("other"), "q=:#\\");
    EXPECT_EQ(props.at("key with=sep"), "value");
    EXPECT_EQ(props.at("pair"), "\xF0\x9F\x98\x80");  // U+1F600 from its UTF-16 halves
    EXPECT_EQ(props.at("lone"), "\xEF\xBF\xBDx");     // a lone surrogate is U+FFFD
    EXPECT_EQ(props.at("upper"), "\xC3\x89\xC3\xA9");
}

TEST(JavaProperties, ContinuationLines) {
    const auto props = ParseJavaProperties(
        "list=one, \\\n"
        "      two, \\\n"
        "\t# not a comment here\n"
        "even=ends in a backslash\\\\\n"
        "next=kept\n"
        "# a comment ending in a backslash does not continue \\\n"
        "after=comment\n"
        "crlf=a\\\r\n   b\r\n"
        "cr=c\r"
        "last=\\\n",
        "test");
    EXPECT_EQ(props.at("list"), "one, two, # not a comment here");
    EXPECT_EQ(props.at("even"), "ends in a backslash\\");
    EXPECT_EQ(props.at("next"), "kept");
    EXPECT_EQ(props.at("after"), "comment");
    EXPECT_EQ(props.at("crlf"), "ab");
    EXPECT_EQ(props.at("cr"), "c");
    EXPECT_EQ(props.at("last"), "");  // a continuation at the end of the text ends the value
}

TEST(JavaProperties, LastValueWinsAndMalformedEscapesFail) {
    EXPECT_EQ(ParseJavaProperties("a=1\na=2\n", "t").at("a"), "2");
    try {
        ParseJavaProperties("ok=1\nbad=\\u12G4\n", "catalogue.properties");
        FAIL() << "expected a FormatError";
    } catch (const FormatError& error) {
        EXPECT_STREQ(error.what(), "catalogue.properties:2: malformed \\uxxxx escape");
    }
    EXPECT_THROW(ParseJavaProperties("short=\\u12", "t"), FormatError);
}

TEST(JavaProperties, DecodesIso88591UnlessUtf8) {
    // "Copyright \xA9" in ISO-8859-1 is not UTF-8: read as Latin-1, kept as UTF-8.
    const std::vector<std::uint8_t> latin1 = {'C', ' ', 0xA9, ' ', 0xE9};
    EXPECT_EQ(PropertiesText(latin1), "C \xC2\xA9 \xC3\xA9");
    const std::vector<std::uint8_t> utf8 = {'C', ' ', 0xC2, 0xA9};
    EXPECT_EQ(PropertiesText(utf8), "C \xC2\xA9");
    // An overlong encoding and a truncated sequence are not UTF-8.
    EXPECT_EQ(PropertiesText({0xC0, 0xAF}), "\xC3\x80\xC2\xAF");
    EXPECT_EQ(PropertiesText({'a', 0xE2, 0x82}), "a\xC3\xA2\xC2\x82");
}

// ---------------------------------------------------------------------------------------------
// Archives.

TEST(FurnitureCatalog, ListsTheModelsOfAnArchive) {
    TempDir dir;
    const auto path = dir / "Test.sh3f";
    WriteZip(path, CubeEntries("model#1=/models/cube/cube.obj\n"));
    const FurnitureCatalog catalogue = ReadFurnitureCatalog(path);
    EXPECT_EQ(catalogue.name, "Test catalogue");
    EXPECT_EQ(catalogue.licence, "Creative Commons Attribution 3.0 license  \xC2\xA9 Somebody");
    ASSERT_EQ(catalogue.models.size(), 1u);
    const FurnitureModel& model = catalogue.models[0];
    EXPECT_EQ(model.catalogue, "Test");
    EXPECT_EQ(model.index, 1);
    EXPECT_EQ(model.id, "cube");
    EXPECT_EQ(model.name, "Cube");
    EXPECT_EQ(model.category, "Miscellaneous");
    EXPECT_EQ(model.creator, "Caf\xC3\xA9 Modeller");
    EXPECT_EQ(model.licence, catalogue.licence);
    EXPECT_EQ(model.licence_file, "models/cube/LICENSE.txt");
    EXPECT_EQ(model.model_path, "models/cube/cube.obj");
    EXPECT_EQ(model.icon_path, "models/cube.png");
    EXPECT_EQ(model.size_cm, Eigen::Vector3d(10, 20, 30));
    Eigen::Matrix3d rotation;
    rotation << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    EXPECT_EQ(model.rotation, rotation);
}

TEST(FurnitureCatalog, LoadsAModelFromInsideTheArchive) {
    TempDir dir;
    const auto path = dir / "Test.sh3f";
    WriteZip(path, CubeEntries("model#1=/models/cube/cube.obj\n"));
    const FurnitureArchive archive(path);
    const FurnitureCatalog catalogue = ReadFurnitureCatalog(archive);
    const TriangleMesh mesh = LoadFurnitureMesh(archive, catalogue.models[0]);
    ASSERT_EQ(mesh.vertices.size(), 8u);
    ASSERT_EQ(mesh.faces.size(), 12u);  // six quads as fans
    ASSERT_EQ(mesh.face_colours.size(), 12u);
    EXPECT_EQ(mesh.face_colours[0], (std::array<std::uint8_t, 3>{255, 0, 0}));
    // The texture named by an absolute Windows path is the file of that name beside the OBJ.
    ASSERT_EQ(mesh.textures.size(), 1u);
    EXPECT_EQ(mesh.ColourAt(4, 0.25f, 0.25f), (std::array<std::uint8_t, 3>{0, 200, 0}));
    EXPECT_EQ(mesh.ColourAt(0, 0.25f, 0.25f), (std::array<std::uint8_t, 3>{255, 0, 0}));
}

TEST(FurnitureCatalog, MissingTextureIsAnErrorNamingTheArchive) {
    TempDir dir;
    const auto path = dir / "Test.sh3f";
    auto entries = CubeEntries("model#1=/models/cube/cube.obj\n");
    entries.erase("models/cube/green.png");
    WriteZip(path, entries);
    const FurnitureArchive archive(path);
    try {
        LoadFurnitureMesh(archive, ReadFurnitureCatalog(archive).models[0]);
        FAIL() << "expected an error";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find(path.string()), std::string::npos) << error.what();
    }
}

TEST(FurnitureCatalog, ReadsEntriesAndRefusesMissingOnes) {
    TempDir dir;
    const auto path = dir / "Test.sh3f";
    WriteZip(path, CubeEntries("model#1=/models/cube/cube.obj\n"));
    const FurnitureArchive archive(path);
    EXPECT_TRUE(archive.Contains("/models/cube/cube.mtl"));
    EXPECT_FALSE(archive.Contains("models/cube/none.mtl"));
    const auto mtl = archive.Read("models/cube/cube.mtl");
    EXPECT_EQ(std::string(mtl.begin(), mtl.end()), kCubeMtl);
    EXPECT_EQ(archive.Entries().size(), 5u);
    try {
        archive.Read("models/cube/none.mtl");
        FAIL() << "expected a FormatError";
    } catch (const FormatError& error) {
        EXPECT_EQ(std::string(error.what()),
                  path.string() + ": 'models/cube/none.mtl': no such entry");
    }
}

TEST(FurnitureCatalog, MissingOrCorruptArchivesAreOneLineErrors) {
    TempDir dir;
    EXPECT_THROW(ReadFurnitureCatalog(dir / "absent.sh3f"), IoError);
    EXPECT_THROW(ReadFurnitureCatalog(dir.path()), IoError);  // a folder

    const auto garbage = dir / "garbage.sh3f";
    WriteText(garbage, std::string(5000, 'x'));
    try {
        ReadFurnitureCatalog(garbage);
        FAIL() << "expected a FormatError";
    } catch (const FormatError& error) {
        const std::string what = error.what();
        EXPECT_EQ(what.rfind(garbage.string() + ": not a readable zip", 0), 0u) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos);
    }

    // A real archive cut in half loses its central directory.
    const auto good = dir / "good.sh3f";
    WriteZip(good, CubeEntries("model#1=/models/cube/cube.obj\n"));
    const std::string bytes = Bytes(good);
    const auto truncated = dir / "truncated.sh3f";
    WriteText(truncated, bytes.substr(0, bytes.size() / 2));
    EXPECT_THROW(ReadFurnitureCatalog(truncated), FormatError);

    // A flipped byte inside an entry's data: the archive opens, the entry fails its CRC.
    std::map<std::string, std::string> entries = {{"PluginFurnitureCatalog.properties", "name=x\n"},
                                                  {"data.bin", std::string(200000, 'a')}};
    const auto flipped = dir / "flipped.sh3f";
    WriteZip(flipped, entries);
    std::string damaged = Bytes(flipped);
    const auto data_at = damaged.find("data.bin");
    ASSERT_NE(data_at, std::string::npos);
    damaged[data_at + 8 + 40] ^= 0x55;  // inside the compressed data after the local header
    WriteText(flipped, damaged);
    const FurnitureArchive archive(flipped);
    try {
        archive.Read("data.bin");
        FAIL() << "expected a FormatError";
    } catch (const FormatError& error) {
        EXPECT_EQ(std::string(error.what()).rfind(flipped.string() + ": 'data.bin': corrupt", 0),
                  0u)
            << error.what();
    }
}

TEST(FurnitureCatalog, IncompleteCataloguesAreErrorsNamingTheFile) {
    TempDir dir;
    const auto no_properties = dir / "NoProperties.sh3f";
    WriteZip(no_properties, {{"models/cube/cube.obj", kCubeObj}});
    try {
        ReadFurnitureCatalog(no_properties);
        FAIL() << "expected a FormatError";
    } catch (const FormatError& error) {
        EXPECT_EQ(std::string(error.what()),
                  no_properties.string() +
                      ": no PluginFurnitureCatalog.properties (not a Sweet Home 3D furniture "
                      "catalogue)");
    }

    const auto no_model = dir / "NoModel.sh3f";
    WriteZip(no_model, CubeEntries(""));
    try {
        ReadFurnitureCatalog(no_model);
        FAIL() << "expected a FormatError";
    } catch (const FormatError& error) {
        EXPECT_EQ(std::string(error.what()),
                  no_model.string() +
                      ":PluginFurnitureCatalog.properties: model 1 ('Cube'): no model path "
                      "(model#1)");
    }

    const auto dangling = dir / "Dangling.sh3f";
    WriteZip(dangling, CubeEntries("model#1=/models/other/other.obj\n"));
    EXPECT_THROW(ReadFurnitureCatalog(dangling), FormatError);

    const auto bad_size = dir / "BadSize.sh3f";
    auto entries = CubeEntries("model#1=/models/cube/cube.obj\n");
    entries["PluginFurnitureCatalog.properties"] += "width#1=-3\n";
    WriteZip(bad_size, entries);
    EXPECT_THROW(ReadFurnitureCatalog(bad_size), FormatError);

    const auto bad_rotation = dir / "BadRotation.sh3f";
    entries = CubeEntries("model#1=/models/cube/cube.obj\n");
    entries["PluginFurnitureCatalog.properties"] += "modelRotation#1=1 0 0\n";
    WriteZip(bad_rotation, entries);
    EXPECT_THROW(ReadFurnitureCatalog(bad_rotation), FormatError);
}

TEST(FurnitureCatalog, StopsAtTheFirstIndexWithoutAName) {
    TempDir dir;
    const auto path = dir / "Gap.sh3f";
    auto entries = CubeEntries("model#1=/models/cube/cube.obj\n");
    // Model 3 without a model 2 is not read (as Sweet Home 3D does not).
    entries["PluginFurnitureCatalog.properties"] += "name#3=Unreached\n";
    WriteZip(path, entries);
    EXPECT_EQ(ReadFurnitureCatalog(path).models.size(), 1u);
}

// ---------------------------------------------------------------------------------------------
// Placement.

TEST(PlaceFurniture, RotatesStretchesAndTurnsZUp) {
    // An asymmetric tetrahedron in Java3D axes: its tip at +z (the front).
    TriangleMesh mesh;
    mesh.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 4, 0}, {0, 0, 8}};
    mesh.faces = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
    FurnitureModel model;
    model.size_cm = {10, 20, 30};  // width, depth, height
    const TriangleMesh placed = PlaceFurniture(mesh, model);
    const auto bounds = placed.Bounds();
    EXPECT_NEAR(bounds[0].x(), -0.05f, 1e-6f);
    EXPECT_NEAR(bounds[1].x(), 0.05f, 1e-6f);
    EXPECT_NEAR(bounds[0].y(), -0.10f, 1e-6f);
    EXPECT_NEAR(bounds[1].y(), 0.10f, 1e-6f);
    EXPECT_NEAR(bounds[0].z(), 0.0f, 1e-6f);
    EXPECT_NEAR(bounds[1].z(), 0.30f, 1e-6f);
    // The front (+z in Java3D) faces -y; Java3D's up (+y) is z.
    EXPECT_NEAR(placed.vertices[3].y(), -0.10f, 1e-6f);
    EXPECT_NEAR(placed.vertices[2].z(), 0.30f, 1e-6f);
    EXPECT_EQ(placed.faces, mesh.faces);

    // modelRotation 1 0 0 0 0 1 0 -1 0 (a z-up model made y-up): (x, y, z) -> (x, z, -y).
    model.rotation << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    const TriangleMesh turned = PlaceFurniture(mesh, model);
    // The tip at z = 8 becomes Java3D y = 8: the top.
    EXPECT_NEAR(turned.vertices[3].z(), 0.30f, 1e-6f);
    // The vertex at y = 4 becomes Java3D z = -4: the back (+y in the world).
    EXPECT_NEAR(turned.vertices[2].y(), 0.10f, 1e-6f);
}

TEST(PlaceFurniture, FlatAxesKeepZeroExtent) {
    TriangleMesh mesh;
    mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}};  // flat in Java3D y (height)
    mesh.faces = {{0, 1, 2}};
    FurnitureModel model;
    model.size_cm = {10, 10, 5};
    const auto bounds = PlaceFurniture(mesh, model).Bounds();
    EXPECT_EQ(bounds[0].z(), 0.0f);
    EXPECT_EQ(bounds[1].z(), 0.0f);
    EXPECT_NEAR(bounds[1].x() - bounds[0].x(), 0.1f, 1e-6f);
}

// ---------------------------------------------------------------------------------------------
// The catalogue table.

const std::string kHeader = "catalogue\tmodel\tcategory\tsize_class\tlicence\tcreator\n";

TEST(CatalogueTable, ReadsRowsAndComments) {
    TempDir dir;
    WriteText(dir / "t.tsv", "# comment\n\n" + kHeader +
                                 "Scopia\tcup\tcup\ttable-top\tCC BY\tScopia\r\n"
                                 "KatorLegaz\tfridge\tfridge\tfurniture\tCC BY US\tKator Legaz\n");
    const auto entries = LoadCatalogueTable(dir / "t.tsv");
    ASSERT_EQ(entries.size(), 2u);
    EXPECT_EQ(entries[0].catalogue, "Scopia");
    EXPECT_EQ(entries[0].model, "cup");
    EXPECT_EQ(entries[0].size_class, SizeClass::kTableTop);
    EXPECT_EQ(entries[0].creator, "Scopia");
    EXPECT_EQ(entries[1].size_class, SizeClass::kFurniture);
    EXPECT_EQ(entries[1].licence, "CC BY US");
}

TEST(CatalogueTable, BadTablesAreErrorsNamingTheLine) {
    TempDir dir;
    const auto path = dir / "t.tsv";
    EXPECT_THROW(LoadCatalogueTable(dir / "absent.tsv"), IoError);
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"catalogue\tmodel\n", ":1: expected the header"},
        {kHeader + "Scopia\tcup\tcup\ttable-top\tCC\n", ":2: 5 fields, expected 6"},
        {kHeader + "Scopia\tcup\tcup\tsmall\tCC\tS\n", ":2: size class 'small'"},
        {kHeader + "Scopia\tcup\tCup mug\ttable-top\tCC\tS\n", ":2: category 'Cup mug'"},
        {kHeader + "Scopia\tcup\tcup\ttable-top\tCC\tS\nScopia\tcup\tmug\ttable-top\tCC\tS\n",
         ":3: Scopia 'cup' listed twice"},
        {kHeader + "Scopia\tcup\tcup\ttable-top\tCC\tS\nScopia\tmug\tcup\tfurniture\tCC\tS\n",
         ":3: category 'cup' is both"},
        {"# only a comment\n", ": no header line"},
    };
    for (const auto& [text, message] : cases) {
        WriteText(path, text);
        try {
            LoadCatalogueTable(path);
            ADD_FAILURE() << "no error for: " << text;
        } catch (const FormatError& error) {
            EXPECT_EQ(std::string(error.what()).rfind(path.string() + message, 0), 0u)
                << error.what();
        }
    }
}

fs::path CommittedTable() { return OE3D_CATALOGUE_TABLE; }

TEST(CatalogueTable, CommittedTableHasFortyCategoriesOfThreeModels) {
    const auto entries = LoadCatalogueTable(CommittedTable());
    std::map<std::string, int> models;
    std::map<SizeClass, std::set<std::string>> classes;
    for (const auto& entry : entries) {
        ++models[entry.category];
        classes[entry.size_class].insert(entry.category);
    }
    EXPECT_GE(models.size(), 40u);
    for (const auto& [category, count] : models) {
        EXPECT_GE(count, 3) << category << " has fewer than 3 models";
    }
    EXPECT_FALSE(classes[SizeClass::kTableTop].empty());
    EXPECT_FALSE(classes[SizeClass::kFurniture].empty());
}

TEST(CatalogueTable, EveryRowNamesADistinctModelOfThePackageThatLoads) {
    const fs::path dir = FURNITURE_DIR_OR_SKIP();
    const auto entries = LoadCatalogueTable(CommittedTable());
    const auto models = ResolveCatalogueEntries(entries, dir);
    ASSERT_EQ(models.size(), entries.size());
    std::map<std::string, std::unique_ptr<FurnitureArchive>> archives;
    std::map<std::string, std::string> seen;  // OBJ bytes -> the row that has them
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const auto& entry = entries[i];
        const auto& model = models[i];
        EXPECT_EQ(model.id, entry.model);
        EXPECT_EQ(model.catalogue, entry.catalogue);
        // The attribution columns say what the catalogue says.
        EXPECT_EQ(model.creator, entry.creator) << entry.catalogue << " " << entry.model;
        EXPECT_EQ(model.licence, entry.licence) << entry.catalogue << " " << entry.model;
        auto& archive = archives[entry.catalogue];
        if (!archive)
            archive = std::make_unique<FurnitureArchive>(dir / (entry.catalogue + ".sh3f"));
        const auto bytes = archive->Read(model.model_path);
        const auto [it, inserted] = seen.emplace(std::string(bytes.begin(), bytes.end()),
                                                 entry.catalogue + " " + entry.model);
        EXPECT_TRUE(inserted) << entry.catalogue << " " << entry.model << " is the same OBJ as "
                              << it->second;
        // The reader takes it whole: MTL, materials and textures.
        EXPECT_FALSE(LoadFurnitureMesh(*archive, model).empty()) << entry.model;
    }
}

TEST(CatalogueTable, ResolvingAModelTheCatalogueLacksFails) {
    const fs::path dir = FURNITURE_DIR_OR_SKIP();
    CatalogueEntry entry{"Scopia", "no-such-model", "cup", SizeClass::kTableTop, "", ""};
    try {
        ResolveCatalogueEntries({entry}, dir);
        FAIL() << "expected a FormatError";
    } catch (const FormatError& error) {
        EXPECT_NE(std::string(error.what()).find("no model 'no-such-model'"), std::string::npos);
    }
    entry.catalogue = "NoSuchCatalogue";
    EXPECT_THROW(ResolveCatalogueEntries({entry}, dir), IoError);
}

TEST(FurnitureCatalog, ReadsEveryCatalogueOfThePackage) {
    const fs::path dir = FURNITURE_DIR_OR_SKIP();
    std::size_t total = 0;
    for (const char* name :
         {"BlendSwap-CC-0", "BlendSwap-CC-BY", "KatorLegaz", "Reallusion", "Scopia"}) {
        const auto catalogue = ReadFurnitureCatalog(dir / (std::string(name) + ".sh3f"));
        EXPECT_FALSE(catalogue.licence.empty()) << name;
        total += catalogue.models.size();
    }
    EXPECT_EQ(total, 820u);
    // ISO-8859-1 decoded: Kator Legaz's licence line has a copyright sign.
    const auto kator = ReadFurnitureCatalog(dir / "KatorLegaz.sh3f");
    EXPECT_NE(kator.licence.find("Copyright \xC2\xA9 2003-2008"), std::string::npos);
}

}  // namespace
}  // namespace oe3d::io
