// Tests of the OBJ + MTL reader: a cube with MTL colours, textured quads (PNG and JPEG), every
// face corner form, negative and forward indices, fan triangulation, the lexical details
// (continuations, comments, CRLF, map_Kd options), reading from a folder, and bad input.
#include "oe3d/io/obj.h"

#include <gtest/gtest.h>

#include <png.h>

#include <csetjmp>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "jpeg_writer.h"
#include "oe3d/core/error.h"
#include "png_writer.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

using Rgb = std::array<std::uint8_t, 3>;

std::vector<std::uint8_t> Bytes(const std::string& text) { return {text.begin(), text.end()}; }

// Serves the files of `files` by name (and counts the reads); IoError for any other.
struct Files {
    std::map<std::string, std::vector<std::uint8_t>> files;
    std::map<std::string, int> reads;

    ResourceReader Reader() {
        return [this](const std::string& relative) {
            ++reads[relative];
            const auto found = files.find(relative);
            if (found == files.end()) throw IoError(relative + ": no such file");
            return found->second;
        };
    }
    void Add(const std::string& name, const std::string& text) { files[name] = Bytes(text); }
};

TriangleMesh Parse(const std::string& obj, Files& files) {
    return ParseObj(Bytes(obj), "t.obj", files.Reader());
}

TriangleMesh Parse(const std::string& obj) {
    Files none;
    return Parse(obj, none);
}

const std::string kCube =
    "# a unit cube, three red faces and three blue ones\n"
    "mtllib cube.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "vn 0 0 1\n"
    "o cube\ng sides\ns 1\n"
    "usemtl red\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\n"
    "usemtl blue\n"
    "f 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
const std::string kCubeMtl =
    "# two materials\nnewmtl red\nNs 10\nKa 0 0 0\nKd 1 0 0\nKs 0.5 0.5 0.5\nillum 2\n\n"
    "newmtl blue\nKd 0 0 1.0\nd 1\n";

TEST(Obj, CubeWithMtlColours) {
    Files files;
    files.Add("cube.mtl", kCubeMtl);
    const TriangleMesh mesh = Parse(kCube, files);
    ASSERT_EQ(mesh.vertices.size(), 8u);
    EXPECT_EQ(mesh.vertices[6], Eigen::Vector3f(1, 1, 1));
    ASSERT_EQ(mesh.faces.size(), 12u);
    EXPECT_EQ(mesh.faces[0], (std::array<std::uint32_t, 3>{0, 3, 2}));
    EXPECT_EQ(mesh.faces[1], (std::array<std::uint32_t, 3>{0, 2, 1}));
    ASSERT_EQ(mesh.face_colours.size(), 12u);
    for (std::size_t f = 0; f < 12; ++f) {
        EXPECT_EQ(mesh.face_colours[f], (f < 6 ? Rgb{255, 0, 0} : Rgb{0, 0, 255})) << f;
        EXPECT_EQ(mesh.ColourAt(f, 0.3f, 0.3f), mesh.face_colours[f]);
    }
    EXPECT_TRUE(mesh.textures.empty());
    EXPECT_TRUE(mesh.face_uvs.empty());
    EXPECT_TRUE(mesh.face_textures.empty());
    EXPECT_TRUE(mesh.has_colour());
    const auto bounds = mesh.Bounds();
    EXPECT_EQ(bounds[0], Eigen::Vector3f(0, 0, 0));
    EXPECT_EQ(bounds[1], Eigen::Vector3f(1, 1, 1));
    EXPECT_EQ(files.reads["cube.mtl"], 1);
}

TEST(Obj, WithoutMaterialsHasNoColour) {
    const TriangleMesh mesh = Parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    ASSERT_EQ(mesh.faces.size(), 1u);
    EXPECT_TRUE(mesh.face_colours.empty());
    EXPECT_FALSE(mesh.has_colour());
    EXPECT_EQ(mesh.ColourAt(0, 0.2f, 0.2f), (Rgb{128, 128, 128}));
}

TEST(Obj, FacesBeforeAnyUsemtlAndMaterialsWithoutKdAreGrey) {
    Files files;
    files.Add("m.mtl", "newmtl plain\nNs 3\nnewmtl grey\nKd 0.2\nnewmtl bright\nKd 2 -1 0.5\n");
    const TriangleMesh mesh = Parse(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl plain\nf 1 2 3\n"
        "usemtl grey\nf 1 2 3\nusemtl bright\nf 1 2 3\n",
        files);
    ASSERT_EQ(mesh.face_colours.size(), 4u);
    EXPECT_EQ(mesh.face_colours[0], (Rgb{128, 128, 128}));
    EXPECT_EQ(mesh.face_colours[1], (Rgb{128, 128, 128}));
    EXPECT_EQ(mesh.face_colours[2], (Rgb{51, 51, 51}));   // "Kd r" is grey r
    EXPECT_EQ(mesh.face_colours[3], (Rgb{255, 0, 128}));  // clamped to [0, 1]
}

// A 2 x 2 texture, top row red green, bottom row blue white.
std::vector<std::uint8_t> QuadrantPng() {
    const std::vector<std::uint16_t> samples = {255, 0, 0,   0,   255, 0,  // top row
                                                0,   0, 255, 255, 255, 255};
    return testing::EncodePng(2, 2, 3, 8, samples);
}

// QuadrantPng as an 8-bit palette image, its first entry transparent (tRNS) when asked.
void OnPngWrite(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + length);
}
void OnPngFlush(png_structp) {}

// The setjmp frame: no locals with destructors.
bool WritePalette(png_structp png, png_infop info, bool transparency) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_IHDR(png, info, 2, 2, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_color palette[4] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
    png_set_PLTE(png, info, palette, 4);
    png_byte alpha[1] = {0};
    if (transparency) png_set_tRNS(png, info, alpha, 1, nullptr);
    png_write_info(png, info);
    png_byte rows[2][2] = {{0, 1}, {2, 3}};
    png_write_row(png, rows[0]);
    png_write_row(png, rows[1]);
    png_write_end(png, nullptr);
    return true;
}

std::vector<std::uint8_t> QuadrantPalettePng(bool transparency) {
    std::vector<std::uint8_t> out;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    png_set_write_fn(png, &out, OnPngWrite, OnPngFlush);
    const bool ok = WritePalette(png, info, transparency);
    png_destroy_write_struct(&png, &info);
    if (!ok) throw std::runtime_error("QuadrantPalettePng: libpng failed");
    return out;
}

const std::string kQuad =
    "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl textured\nf 1/1 2/2 3/3 4/4\n";

void ExpectQuadrants(const TriangleMesh& mesh, int tolerance) {
    ASSERT_EQ(mesh.faces.size(), 2u);
    ASSERT_EQ(mesh.textures.size(), 1u);
    ASSERT_EQ(mesh.face_textures, (std::vector<std::int32_t>{0, 0}));
    ASSERT_EQ(mesh.face_uvs.size(), 2u);
    EXPECT_EQ(mesh.face_uvs[1][1], Eigen::Vector2f(1, 1));
    // Face 0 has the corners (0, 0), (1, 0), (1, 1); face 1 (0, 0), (1, 1), (0, 1).
    struct Probe {
        std::size_t face;
        float b1, b2;
        Rgb expected;
    };
    const Probe probes[] = {{0, 0.05f, 0.05f, {0, 0, 255}},     // bottom left
                            {0, 0.9f, 0.05f, {255, 255, 255}},  // bottom right
                            {1, 0.05f, 0.9f, {255, 0, 0}},      // top left
                            {1, 0.7f, 0.25f, {0, 255, 0}}};     // top right
    for (const Probe& probe : probes) {
        const Rgb got = mesh.ColourAt(probe.face, probe.b1, probe.b2);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(got[c], probe.expected[c], tolerance)
                << "face " << probe.face << " at " << probe.b1 << ", " << probe.b2;
        }
    }
}

TEST(Obj, TexturedQuadPng) {
    Files files;
    files.Add("quad.mtl", "newmtl textured\nKd 0.5 0.5 0.5\nmap_Kd quad.png\n");
    files.files["quad.png"] = QuadrantPng();
    const TriangleMesh mesh = Parse(kQuad, files);
    ExpectQuadrants(mesh, 0);
    EXPECT_EQ(mesh.textures[0].name, "quad.png");
    EXPECT_EQ(mesh.textures[0].width, 2);
    EXPECT_EQ(mesh.face_colours[0], (Rgb{128, 128, 128}));  // the Kd, for untextured use
}

TEST(Obj, PaletteTexturesWithAndWithoutTransparency) {
    for (const bool transparency : {false, true}) {
        Files files;
        files.Add("quad.mtl", "newmtl textured\nmap_Kd quad.png\n");
        files.files["quad.png"] = QuadrantPalettePng(transparency);
        ExpectQuadrants(Parse(kQuad, files), 0);  // the transparent entry keeps its colour
    }
}

// A 16 x 16 texture whose 8 x 8 quadrants are those of QuadrantPng.
std::vector<std::uint8_t> QuadrantJpeg(bool progressive) {
    std::vector<std::uint8_t> rgb;
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 16; ++x) {
            const Rgb colour = y < 8 ? (x < 8 ? Rgb{255, 0, 0} : Rgb{0, 255, 0})
                                     : (x < 8 ? Rgb{0, 0, 255} : Rgb{255, 255, 255});
            rgb.insert(rgb.end(), colour.begin(), colour.end());
        }
    }
    return testing::EncodeJpeg(16, 16, rgb, {.quality = 100, .progressive = progressive});
}

TEST(Obj, TexturedQuadJpegBaselineAndProgressive) {
    for (const bool progressive : {false, true}) {
        Files files;
        files.Add("quad.mtl", "newmtl textured\nmap_Kd quad.jpg\n");
        files.files["quad.jpg"] = QuadrantJpeg(progressive);
        const TriangleMesh mesh = Parse(kQuad, files);
        ExpectQuadrants(mesh, 40);  // chroma subsampling blurs the quadrants' borders
        EXPECT_EQ(mesh.textures[0].width, 16);
    }
}

TEST(Obj, GreyAndCmykJpegTextures) {
    // Grey: the quadrants' luma (red 76, green 150, blue 29, white 255).
    std::vector<std::uint8_t> grey, cmyk;
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 16; ++x) {
            const int quadrant = (y < 8 ? 0 : 2) + (x < 8 ? 0 : 1);
            grey.push_back(std::array<std::uint8_t, 4>{76, 150, 29, 255}[quadrant]);
            // Adobe's inverted CMYK (255 = no ink): red is C 0 M 1 Y 1 K 0, and so on.
            const std::array<std::uint8_t, 4> inks[4] = {
                {0, 255, 255, 0}, {255, 0, 255, 0}, {255, 255, 0, 0}, {0, 0, 0, 0}};
            for (const std::uint8_t ink : inks[quadrant]) cmyk.push_back(255 - ink);
        }
    }
    Files files;
    files.Add("quad.mtl", "newmtl textured\nmap_Kd quad.jpg\n");
    files.files["quad.jpg"] = testing::EncodeJpeg(16, 16, cmyk, {.quality = 100, .components = 4});
    ExpectQuadrants(Parse(kQuad, files), 40);
    files.files["quad.jpg"] = testing::EncodeJpeg(16, 16, grey, {.quality = 100, .components = 1});
    const TriangleMesh mesh = Parse(kQuad, files);
    const Rgb top_right = mesh.ColourAt(1, 0.7f, 0.25f);
    EXPECT_NEAR(top_right[0], 150, 8);
    EXPECT_EQ(top_right[0], top_right[1]);
    EXPECT_EQ(top_right[0], top_right[2]);
}

TEST(Obj, TexturesAreReadOnceAndOnlyWhenShown) {
    Files files;
    files.Add("quad.mtl",
              "newmtl textured\nmap_Kd quad.png\nnewmtl again\nmap_Kd quad.png\n"
              "newmtl unused\nmap_Kd missing.png\nnewmtl no_uvs\nKd 0 1 0\nmap_Kd gone.png\n");
    files.files["quad.png"] = QuadrantPng();
    const TriangleMesh mesh = Parse(kQuad +
                                        "usemtl again\nf 1/1 2/2 3/3\n"
                                        "usemtl no_uvs\nf 1 2 3\nf 1/1 2/2 3\n",
                                    files);
    ASSERT_EQ(mesh.faces.size(), 5u);
    EXPECT_EQ(mesh.textures.size(), 1u);
    EXPECT_EQ(files.reads["quad.png"], 1);
    EXPECT_EQ(files.reads.count("missing.png"), 0u);
    EXPECT_EQ(files.reads.count("gone.png"), 0u);
    EXPECT_EQ(mesh.face_textures, (std::vector<std::int32_t>{0, 0, 0, -1, -1}));
    EXPECT_EQ(mesh.ColourAt(3, 0.3f, 0.3f), (Rgb{0, 255, 0}));
    EXPECT_EQ(mesh.ColourAt(4, 0.3f, 0.3f), (Rgb{0, 255, 0}));  // a corner without vt
}

TEST(Obj, EveryCornerForm) {
    const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n";
    for (const std::string face : {"f 1 2 3", "f 1/1 2/2 3/3", "f 1//1 2//1 3//1",
                                   "f 1/1/1 2/2/1 3/3/1", "f +1/+1 2/2 3/3"}) {
        const TriangleMesh mesh = Parse(head + face + "\n");
        ASSERT_EQ(mesh.faces.size(), 1u) << face;
        EXPECT_EQ(mesh.faces[0], (std::array<std::uint32_t, 3>{0, 1, 2})) << face;
    }
}

TEST(Obj, NegativeIndicesCountBackFromTheLastDefined) {
    const TriangleMesh mesh = Parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -3 -1\n");
    ASSERT_EQ(mesh.faces.size(), 2u);
    EXPECT_EQ(mesh.faces[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(mesh.faces[1], (std::array<std::uint32_t, 3>{0, 1, 3}));
}

TEST(Obj, NegativeTextureIndices) {
    Files files;
    files.Add("quad.mtl", "newmtl textured\nmap_Kd quad.png\n");
    files.files["quad.png"] = QuadrantPng();
    const TriangleMesh mesh = Parse(
        "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
        "usemtl textured\nf -4/-4 -3/-3 -2/-2 -1/-1\n",
        files);
    ExpectQuadrants(mesh, 0);
}

TEST(Obj, ForwardReferencesAreResolvedAtTheEnd) {
    const TriangleMesh mesh = Parse("v 0 0 0\nf 1/2 2/1 3/2\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 1\n");
    ASSERT_EQ(mesh.faces.size(), 1u);
    EXPECT_EQ(mesh.faces[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
}

TEST(Obj, PolygonsAreFans) {
    const TriangleMesh mesh = Parse("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n");
    ASSERT_EQ(mesh.faces.size(), 3u);
    EXPECT_EQ(mesh.faces[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(mesh.faces[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
    EXPECT_EQ(mesh.faces[2], (std::array<std::uint32_t, 3>{0, 3, 4}));
}

TEST(Obj, FacesWithARepeatedCornerAreDropped) {
    const TriangleMesh mesh =
        Parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 2\nf 1 2\nf 3\nf 1 2 2 3\nf 1 2 3\n");
    // "f 1 2 2 3" keeps its triangle (1, 2, 3) and drops (1, 2, 2).
    ASSERT_EQ(mesh.faces.size(), 2u);
    EXPECT_EQ(mesh.faces[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(mesh.faces[1], (std::array<std::uint32_t, 3>{0, 1, 2}));
}

TEST(Obj, ContinuationsCommentsCrlfAndIgnoredStatements) {
    Files files;
    files.Add("a.mtl", "newmtl a\r\nKd 1 0 0 # red\r\n");
    files.Add("b.mtl", "newmtl b\nKd \\\n 0 1 0\n");
    files.Add("c.mtl", "newmtl name with blanks\nKd 0 0 1\n");
    const TriangleMesh mesh = Parse(
        "# comment\r\nmtllib a.mtl b.mtl # two libraries\r\nmtllib c.mtl a.mtl\r\n"
        "v 0 0 0 1.0\r\nv 1 0 0 0.5 0.5 0.5\r\nv 0 \\\r\n 1 0\r\nv 1 1 0 #glued\r\n"
        "vp 0.5\r\nl 1 2\r\np 1\r\ncstype bezier\r\n\r\n   \r\n\t# indented comment\r\n"
        "usemtl a\r\nf 1 2 \\\n 3\r\nusemtl b  \r\nf 2 4 3 # a comment\r\n"
        "usemtl name with blanks\nf 1 2 4",
        files);
    ASSERT_EQ(mesh.vertices.size(), 4u);
    EXPECT_EQ(mesh.vertices[2], Eigen::Vector3f(0, 1, 0));
    EXPECT_EQ(mesh.vertices[3], Eigen::Vector3f(1, 1, 0));
    ASSERT_EQ(mesh.faces.size(), 3u);
    EXPECT_EQ(mesh.faces[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(mesh.face_colours[0], (Rgb{255, 0, 0}));
    EXPECT_EQ(mesh.face_colours[1], (Rgb{0, 255, 0}));
    EXPECT_EQ(mesh.face_colours[2], (Rgb{0, 0, 255}));
    EXPECT_EQ(files.reads["a.mtl"], 1);
}

TEST(Obj, MapKdOptionsAndFileNames) {
    for (const std::string map :
         {"map_Kd -s 1 1 1 -o 0.5 0 -bm 0.3 -clamp on -mm 0 1 -imfchan r my texture.png",
          "map_Kd -blendu off -blendv on -s 2 my texture.png", "map_Kd my texture.png  # note",
          "map_Kd -texres 512 -t 0.1 0.1 my texture.png"}) {
        Files files;
        files.Add("quad.mtl", "newmtl textured\n" + map + "\n");
        files.files["my texture.png"] = QuadrantPng();
        ExpectQuadrants(Parse(kQuad, files), 0);
    }
    Files files;
    files.Add("sub/quad.mtl", "newmtl textured\nmap_Kd ..\\maps\\quad.png\n");
    files.files["../maps/quad.png"] = QuadrantPng();
    ExpectQuadrants(Parse("mtllib sub\\quad.mtl\n" + kQuad.substr(kQuad.find('\n') + 1), files), 0);
}

TEST(Obj, MtllibAfterUsemtl) {
    Files files;
    files.Add("late.mtl", "newmtl late\nKd 0 1 0\n");
    const TriangleMesh mesh =
        Parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl late\nf 1 2 3\nmtllib late.mtl\n", files);
    EXPECT_EQ(mesh.face_colours[0], (Rgb{0, 255, 0}));
}

TEST(Obj, LoadsFromItsFolder) {
    testing::TempDir dir;
    std::filesystem::create_directories(dir / "maps");
    testing::WriteBytes(dir / "quad.obj", Bytes(kQuad));
    testing::WriteBytes(dir / "quad.mtl", Bytes("newmtl textured\nmap_Kd maps\\quad.png\n"));
    testing::WriteBytes(dir / "maps" / "quad.png", QuadrantPng());
    ExpectQuadrants(LoadObj(dir / "quad.obj"), 0);
    EXPECT_THROW(LoadObj(dir / "missing.obj"), IoError);
    std::filesystem::remove(dir / "maps" / "quad.png");
    try {
        LoadObj(dir / "quad.obj");
        ADD_FAILURE() << "no error for a missing texture";
    } catch (const FormatError& error) {
        const std::string message = error.what();
        EXPECT_NE(
            message.find((dir / "quad.obj").string() + ": quad.mtl:2: map_Kd 'maps/quad.png'"),
            std::string::npos)
            << message;
        EXPECT_NE(message.find("no such file"), std::string::npos) << message;
    }
}

// `parse` throws E whose message starts with `prefix`, holds `fragment` and is one line.
template <typename E, typename F>
void ExpectError(F parse, const std::string& prefix, const std::string& fragment) {
    try {
        parse();
        ADD_FAILURE() << "no error; expected: " << prefix << " ... " << fragment;
    } catch (const E& error) {
        const std::string message = error.what();
        EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
        EXPECT_NE(message.find(fragment), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    } catch (const std::exception& error) {
        ADD_FAILURE() << "wrong exception type: " << error.what();
    }
}

void ExpectFormatError(const std::string& obj, const std::string& prefix,
                       const std::string& fragment) {
    ExpectError<FormatError>([&] { Parse(obj); }, prefix, fragment);
}

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

TEST(ObjBadInput, NoFaces) {
    ExpectError<InvalidInput>([] { Parse(""); }, "t.obj: ", "no faces");
    ExpectError<InvalidInput>([] { Parse(kTriangle + "vt 0 0\nl 1 2\n"); }, "t.obj: ", "no faces");
    ExpectError<InvalidInput>([] { Parse(kTriangle + "f 1 1 2\nf 1 2\n"); }, "t.obj: ", "no faces");
    const std::string binary("\x7f\x45LF\x02\x01\x01\0\0\0\0\0\0\0\0\0", 16);
    ExpectError<InvalidInput>([&] { Parse(binary); }, "t.obj: ", "no faces");
}

TEST(ObjBadInput, NonFiniteVertices) {
    ExpectFormatError("v 0 0 0\nv nan 0 0\n", "t.obj:2: ", "vertex 2 is not finite");
    ExpectFormatError("v 0 -inf 0\n", "t.obj:1: ", "vertex 1 is not finite");
    ExpectFormatError("v 0 0 1e39\n", "t.obj:1: ", "vertex 1 is not finite");  // beyond float
    ExpectFormatError("vt 0 nan\n", "t.obj:1: ", "texture coordinate 1 is not finite");
}

TEST(ObjBadInput, MalformedNumbers) {
    ExpectFormatError("v 1 2 x\n", "t.obj:1: ", "'x' in vertex is not a number");
    ExpectFormatError("v 1.2.3 0 0\n", "t.obj:1: ", "'1.2.3' in vertex is not a number");
    ExpectFormatError("v 1,5 0 0\n", "t.obj:1: ", "'1,5' in vertex is not a number");
    ExpectFormatError("v ++1 0 0\n", "t.obj:1: ", "'++1' in vertex is not a number");
    ExpectFormatError("\n\nv 1 2\n", "t.obj:3: ", "vertex has too few numbers");
    ExpectFormatError("vt\n", "t.obj:1: ", "texture coordinate has too few numbers");
    ExpectFormatError("vt 0.5 half\n", "t.obj:1: ", "'half' in texture coordinate");
    ExpectFormatError(kTriangle + "f 1 2 x\n", "t.obj:4: ", "malformed face corner 'x'");
    ExpectFormatError(kTriangle + "f 1 2 3.0\n", "t.obj:4: ", "malformed face corner '3.0'");
    ExpectFormatError(kTriangle + "f 1/ 2 3\n", "t.obj:4: ", "malformed face corner '1/'");
    ExpectFormatError(kTriangle + "vt 0 0\nf 1/1/ 2 3\n", "t.obj:5: ", "'1/1/'");
    ExpectFormatError(kTriangle + "f 1// 2 3\n", "t.obj:4: ", "'1//'");
    ExpectFormatError(kTriangle + "f 1/1/1/1 2 3\n", "t.obj:4: ", "'1/1/1/1'");
    ExpectFormatError(kTriangle + "f +-1 2 3\n", "t.obj:4: ", "'+-1'");
    ExpectFormatError(kTriangle + "f\n", "t.obj:4: ", "face without corners");
}

TEST(ObjBadInput, IndicesOutOfRange) {
    ExpectFormatError(kTriangle + "f 1 2 4\n",
                      "t.obj:4: ", "vertex index 4 is out of range (the file defines 3)");
    ExpectFormatError(kTriangle + "f 1 2 0\n", "t.obj:4: ", "vertex index 0 is out of range");
    ExpectFormatError(kTriangle + "f -4 -2 -1\n",
                      "t.obj:4: ", "vertex index -4 is out of range (3 defined so far)");
    ExpectFormatError(kTriangle + "f 1 2 99999999999\n",
                      "t.obj:4: ", "vertex index 99999999999 is out of range");
    ExpectFormatError(kTriangle + "f 1 2 99999999999999999999\n",
                      "t.obj:4: ", "malformed face corner");
    ExpectFormatError(kTriangle + "vt 0 0\nf 1/1 2/1 3/2\n",
                      "t.obj:5: ", "texture index 2 is out of range (the file defines 1)");
    ExpectFormatError(kTriangle + "vt 0 0\nf 1/1 2/1 3/-2\n",
                      "t.obj:5: ", "texture index -2 is out of range");
}

TEST(ObjBadInput, Materials) {
    Files files;
    files.Add("m.mtl", "newmtl known\nKd 1 1 1\n");
    ExpectError<FormatError>(
        [&] {
            Parse("mtllib m.mtl\n" + kTriangle + "usemtl known\nf 1 2 3\nusemtl other\n", files);
        },
        "t.obj:7: ", "usemtl 'other': no mtllib defines that material");
    ExpectError<FormatError>([&] { Parse(kTriangle + "usemtl known\nf 1 2 3\n"); },
                             "t.obj:4: ", "usemtl 'known': no mtllib defines");
    ExpectError<FormatError>([&] { Parse(kTriangle + "mtllib gone.mtl\nf 1 2 3\n", files); },
                             "t.obj:4: ", "cannot read mtllib 'gone.mtl': gone.mtl: no such file");
    ExpectError<FormatError>([&] { Parse("mtllib\n" + kTriangle + "f 1 2 3\n", files); },
                             "t.obj:1: ", "mtllib without a file name");
    ExpectError<FormatError>([&] { Parse(kTriangle + "usemtl\nf 1 2 3\n", files); },
                             "t.obj:4: ", "usemtl without a name");
}

TEST(ObjBadInput, MalformedMtl) {
    auto parse_with = [](const std::string& mtl) {
        Files files;
        files.Add("m.mtl", mtl);
        Parse("mtllib m.mtl\n" + kTriangle + "usemtl a\nf 1 2 3\n", files);
    };
    ExpectError<FormatError>([&] { parse_with("newmtl a\nKd 1 x 0\n"); },
                             "t.obj: m.mtl:2: ", "'x' in Kd is not a finite number");
    ExpectError<FormatError>([&] { parse_with("newmtl a\nKd nan 0 0\n"); },
                             "t.obj: m.mtl:2: ", "'nan' in Kd is not a finite number");
    ExpectError<FormatError>([&] { parse_with("newmtl a\nKd\n"); },
                             "t.obj: m.mtl:2: ", "Kd without a colour");
    ExpectError<FormatError>([&] { parse_with("newmtl\n"); },
                             "t.obj: m.mtl:1: ", "newmtl without a name");
    ExpectError<FormatError>([&] { parse_with("newmtl a\nmap_Kd\n"); },
                             "t.obj: m.mtl:2: ", "map_Kd without a file name");
    ExpectError<FormatError>([&] { parse_with("newmtl a\nmap_Kd -s 1 2 3\n"); },
                             "t.obj: m.mtl:2: ", "map_Kd without a file name");
    ExpectError<FormatError>([&] { parse_with("newmtl a\nmap_Kd -bm\n"); },
                             "t.obj: m.mtl:2: ", "map_Kd option -bm lacks its value");
}

TEST(ObjBadInput, Textures) {
    auto parse_with = [](const std::vector<std::uint8_t>* texture) {
        Files files;
        files.Add("quad.mtl", "newmtl textured\n\nmap_Kd -s 1 1 t.png\n");
        if (texture != nullptr) files.files["t.png"] = *texture;
        Parse(kQuad, files);
    };
    const std::string prefix = "t.obj: quad.mtl:3: map_Kd 't.png': ";
    ExpectError<FormatError>([&] { parse_with(nullptr); }, prefix,
                             "cannot read the texture: t.png: no such file");
    const std::vector<std::uint8_t> text = Bytes("GIF89a not an image");
    ExpectError<FormatError>([&] { parse_with(&text); }, prefix, "not a PNG or JPEG image");
    std::vector<std::uint8_t> png = QuadrantPng();
    png.resize(png.size() - 20);
    ExpectError<FormatError>([&] { parse_with(&png); }, prefix, "PNG: ");
    std::vector<std::uint8_t> jpeg = QuadrantJpeg(false);
    const std::vector<std::uint8_t> truncated(jpeg.begin(), jpeg.begin() + jpeg.size() / 2);
    ExpectError<FormatError>([&] { parse_with(&truncated); }, prefix, "JPEG: ");
    // Cut inside the image data: libjpeg would pad it with grey and warn.
    const std::vector<std::uint8_t> cut_scan(jpeg.begin(), jpeg.end() - 12);
    ExpectError<FormatError>([&] { parse_with(&cut_scan); }, prefix,
                             "JPEG: Premature end of JPEG file");
    const std::vector<std::uint8_t> header_only(jpeg.begin(), jpeg.begin() + 20);
    ExpectError<FormatError>([&] { parse_with(&header_only); }, prefix, "JPEG: ");
    const std::vector<std::uint8_t> flat(8 * 8, 100);
    const std::vector<std::uint8_t> scans =
        testing::EncodeJpeg(8, 8, flat, {.components = 1, .many_scans = true});
    ExpectError<FormatError>([&] { parse_with(&scans); }, prefix, "JPEG: more than 500 scans");
    const std::vector<std::uint16_t> row(9000 * 3, 7);
    const std::vector<std::uint8_t> wide = testing::EncodePng(9000, 1, 3, 8, row);
    ExpectError<FormatError>([&] { parse_with(&wide); }, prefix,
                             "PNG of 9000 x 1 pixels (a texture has 1 to 8192 pixels a side)");
}

TEST(ObjBadInput, ReaderThatThrows) {
    const ResourceReader refuse = [](const std::string& relative) -> std::vector<std::uint8_t> {
        throw IoError("archive.zip: no entry " + relative);
    };
    // An OBJ that names no library needs none.
    EXPECT_EQ(ParseObj(Bytes(kTriangle + "f 1 2 3\n"), "t.obj", refuse).faces.size(), 1u);
    ExpectError<FormatError>(
        [&] { ParseObj(Bytes("mtllib m.mtl\n"), "t.obj", refuse); },
        "t.obj:1: ", "cannot read mtllib 'm.mtl': archive.zip: no entry m.mtl");
}

}  // namespace
}  // namespace oe3d::io
