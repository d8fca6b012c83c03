// Tests of the Washington RGB-D crop reader on the five real views of fixtures/wrgbd_crops:
// point counts, a hand-computed pixel, colour, frames and intrinsics, a mask written here (in a
// temporary folder, never beside the data), the depth band, every bad input, LoadCloud's
// dispatch and dataset listing.
//
// The expected counts and pixel values were read from the PNGs with an independent decoder (a
// few lines of Python over zlib, not libpng): valid (non-zero) depth pixels per view, and crop
// pixel (45, 15) of ball_1_1_2: depth 750 mm, RGB (245, 119, 28).
#include "oe3d/io/wrgbd_crop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "oe3d/core/error.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/io/pcd.h"
#include "png_writer.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

constexpr const char* kBall1 = "fixtures/wrgbd_crops/ball/ball_1/ball_1_1_2_depthcrop.png";
constexpr const char* kBottle =
    "fixtures/wrgbd_crops/water_bottle/water_bottle_2/water_bottle_2_1_1_depthcrop.png";

struct FixtureView {
    const char* relative;  // under fixtures/wrgbd_crops
    int width, height, loc_x, loc_y;
    std::size_t valid;  // non-zero depth pixels
};

const FixtureView kViews[] = {
    {"ball/ball_1/ball_1_1_2_depthcrop.png", 60, 57, 290, 292, 2364},
    {"ball/ball_2/ball_2_2_30_depthcrop.png", 54, 74, 231, 278, 2138},
    {"spray/spray_1/spray_1_1_2_depthcrop.png", 69, 140, 207, 287, 6726},
    {"spray/spray_3/spray_3_2_30_depthcrop.png", 63, 140, 165, 276, 4722},
    {"water_bottle/water_bottle_2/water_bottle_2_1_1_depthcrop.png", 72, 175, 280, 118, 5595},
};

// Copies a view's files (depth, colour, loc) into `folder`; returns the new depth crop's path.
fs::path CopyView(const fs::path& depth, const fs::path& folder) {
    fs::create_directories(folder);
    const WrgbdCropFiles files = WrgbdCropFilesOf(depth);
    for (const fs::path& file : {files.depth, files.colour, files.loc}) {
        fs::copy_file(file, folder / file.filename(), fs::copy_options::overwrite_existing);
    }
    return folder / depth.filename();
}

void WriteText(const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// Expects `load` to throw E with a one-line message containing `file`'s name and `fragment`.
template <typename E, typename F>
void ExpectError(F load, const fs::path& file, const std::string& fragment) {
    try {
        load();
        ADD_FAILURE() << "no error; expected " << fragment;
    } catch (const E& error) {
        const std::string what = error.what();
        EXPECT_NE(what.find(file.filename().string()), std::string::npos) << what;
        EXPECT_NE(what.find(fragment), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    } catch (const std::exception& error) {
        ADD_FAILURE() << "wrong error type: " << error.what();
    }
}

TEST(WrgbdCrop, PointCountsAreTheValidDepthPixels) {
    const fs::path root = OE3D_DATA_OR_SKIP("fixtures/wrgbd_crops");
    for (const FixtureView& view : kViews) {
        SCOPED_TRACE(view.relative);
        const PointCloud cloud = LoadWrgbdCrop(root / view.relative);
        EXPECT_EQ(cloud.size(), view.valid);
        EXPECT_EQ(cloud.width, view.width);
        EXPECT_EQ(cloud.height, view.height);
        ASSERT_EQ(cloud.pixel.size(), cloud.size());
        ASSERT_EQ(cloud.colours.size(), cloud.size());
        ASSERT_EQ(cloud.image_coords.size(), cloud.size());
        EXPECT_FALSE(cloud.has_normals());
        for (std::size_t i = 0; i < cloud.size(); ++i) {
            if (i > 0) {
                EXPECT_LT(cloud.pixel[i - 1], cloud.pixel[i]);  // row-major, unique
            }
            const int u = cloud.pixel[i] % view.width, v = cloud.pixel[i] / view.width;
            EXPECT_EQ(cloud.image_coords[i], Eigen::Vector2i(view.loc_x + u, view.loc_y + v));
            EXPECT_TRUE(cloud.points[i].allFinite());
            EXPECT_GT(cloud.points[i].z(), 0.5f);  // the objects stand 0.6 to 1.2 m away
            EXPECT_LT(cloud.points[i].z(), 1.2f);
        }
    }
}

TEST(WrgbdCrop, HandComputedPixel) {
    const PointCloud cloud = LoadWrgbdCrop(OE3D_DATA_OR_SKIP(kBall1));
    // Crop pixel (45, 15) + corner (290, 292) = frame pixel (335, 307), depth 750 mm:
    // X = (335 - 320) * 0.75 / 570.3 = 0.0197264597, Y = (307 - 240) * 0.75 / 570.3 = 0.0881115202.
    const std::int32_t pixel = 15 * 60 + 45;
    const auto it = std::find(cloud.pixel.begin(), cloud.pixel.end(), pixel);
    ASSERT_NE(it, cloud.pixel.end());
    const std::size_t i = static_cast<std::size_t>(it - cloud.pixel.begin());
    EXPECT_NEAR(cloud.points[i].x(), 0.0197264597, 1e-7);
    EXPECT_NEAR(cloud.points[i].y(), 0.0881115202, 1e-7);
    EXPECT_FLOAT_EQ(cloud.points[i].z(), 0.75f);
    EXPECT_EQ(cloud.image_coords[i], Eigen::Vector2i(335, 307));
    EXPECT_EQ(cloud.colours[i], (std::array<std::uint8_t, 3>{245, 119, 28}));
    // Pixel (12, 40) has no depth: no point.
    EXPECT_EQ(std::find(cloud.pixel.begin(), cloud.pixel.end(), 40 * 60 + 12), cloud.pixel.end());
}

TEST(WrgbdCrop, FramesAndIntrinsics) {
    const fs::path depth = OE3D_DATA_OR_SKIP(kBall1);
    const PointCloud camera = LoadWrgbdCrop(depth);
    WrgbdCropParams pcd_frame;
    pcd_frame.frame = CropFrame::kWrgbdPcd;
    const PointCloud pcd = LoadWrgbdCrop(depth, pcd_frame);
    WrgbdCropParams wide;
    wide.fx = 2 * 570.3f;
    wide.cy = 250.0f;
    const PointCloud other = LoadWrgbdCrop(depth, wide);
    ASSERT_EQ(pcd.size(), camera.size());
    ASSERT_EQ(other.size(), camera.size());
    for (std::size_t i = 0; i < camera.size(); ++i) {
        const Eigen::Vector3f& p = camera.points[i];
        EXPECT_EQ(pcd.points[i], Eigen::Vector3f(p.x(), p.z(), -p.y()));  // y forward, z up
        EXPECT_NEAR(other.points[i].x(), p.x() / 2, 1e-7);
        const float v = static_cast<float>(camera.image_coords[i].y());
        EXPECT_NEAR(other.points[i].y(), (v - 250.0f) * p.z() / 570.3f, 1e-6);
        EXPECT_EQ(other.points[i].z(), p.z());
    }
    WrgbdCropParams bad;
    bad.fx = 0;
    EXPECT_THROW(LoadWrgbdCrop(depth, bad), InvalidArgument);
    bad = {};
    bad.depth_band = std::nanf("");
    EXPECT_THROW(LoadWrgbdCrop(depth, bad), InvalidArgument);
    bad = {};
    bad.frame_width = 0;
    EXPECT_THROW(LoadWrgbdCrop(depth, bad), InvalidArgument);
}

TEST(WrgbdCrop, MaskSelectsItsPixels) {
    const fs::path source = OE3D_DATA_OR_SKIP(kBall1);
    TempDir dir;
    const fs::path depth = CopyView(source, dir / "ball_1");
    const WrgbdCropFiles files = WrgbdCropFilesOf(depth);
    // The left half of the crop (u < 30): 897 valid depth pixels there.
    std::vector<std::uint16_t> mask(60 * 57, 0);
    for (int v = 0; v < 57; ++v) {
        for (int u = 0; u < 30; ++u) mask[static_cast<std::size_t>(v * 60 + u)] = 255;
    }
    testing::WritePng(files.mask, 60, 57, 1, 8, mask);
    const PointCloud masked = LoadWrgbdCrop(depth);
    EXPECT_EQ(masked.size(), 897u);
    for (const std::int32_t pixel : masked.pixel) EXPECT_LT(pixel % 60, 30);
    EXPECT_EQ(WrgbdCropInputs(depth).size(), 4u);
    EXPECT_EQ(CloudInputs(depth).back(), files.mask);

    WrgbdCropParams no_mask;
    no_mask.use_mask = false;
    EXPECT_EQ(LoadWrgbdCrop(depth, no_mask).size(), 2364u);
    EXPECT_EQ(WrgbdCropInputs(depth, no_mask).size(), 3u);

    // An RGB mask, interlaced, 16 bits: any non-zero channel is inside.
    std::vector<std::uint16_t> rgb(60 * 57 * 3, 0);
    for (std::size_t i = 0; i < mask.size(); ++i) rgb[3 * i + 2] = mask[i] ? 1 : 0;
    testing::WritePng(files.mask, 60, 57, 3, 16, rgb, /*interlaced=*/true);
    const PointCloud rgb_masked = LoadWrgbdCrop(depth);
    EXPECT_EQ(rgb_masked.points, masked.points);

    // A mask of another size, and one that leaves no point.
    testing::WritePng(files.mask, 59, 57, 1, 8, std::vector<std::uint16_t>(59 * 57, 255));
    ExpectError<FormatError>([&] { LoadWrgbdCrop(depth); }, files.mask,
                             "mask of 59 x 57 pixels, the depth crop has 60 x 57");
    testing::WritePng(files.mask, 60, 57, 1, 8, std::vector<std::uint16_t>(60 * 57, 0));
    ExpectError<FormatError>([&] { LoadWrgbdCrop(depth); }, files.mask,
                             "no pixel with a valid depth inside the mask");
}

// Two decode threads (the colour crop and the mask beside the depth crop) give the same cloud
// as one, and the same errors, the depth crop's first.
TEST(WrgbdCrop, TwoDecodeThreadsReadTheSameCloud) {
    const fs::path root = OE3D_DATA_OR_SKIP("fixtures/wrgbd_crops");
    const fs::path source = OE3D_DATA_OR_SKIP(kBall1);
    WrgbdCropParams two;
    two.decode_threads = 2;
    const auto same = [](const PointCloud& a, const PointCloud& b) {
        EXPECT_EQ(a.points, b.points);
        EXPECT_EQ(a.colours, b.colours);
        EXPECT_EQ(a.image_coords, b.image_coords);
        EXPECT_EQ(a.pixel, b.pixel);
        EXPECT_EQ(a.width, b.width);
        EXPECT_EQ(a.height, b.height);
    };
    for (const FixtureView& view : kViews) {
        SCOPED_TRACE(view.relative);
        same(LoadWrgbdCrop(root / view.relative, two), LoadWrgbdCrop(root / view.relative));
    }
    TempDir dir;
    const fs::path depth = CopyView(source, dir.path());
    const WrgbdCropFiles files = WrgbdCropFilesOf(depth);
    std::vector<std::uint16_t> mask(60 * 57, 0);
    for (std::size_t i = 0; i < mask.size(); i += 3) mask[i] = 255;
    testing::WritePng(files.mask, 60, 57, 1, 8, mask);
    same(LoadWrgbdCrop(depth, two), LoadWrgbdCrop(depth));
    // A corrupt colour crop: its error, from the second thread; with the depth crop corrupt
    // too, the depth crop's error.
    WriteText(files.colour, "\x89PNG\r\n\x1a\n not a png");
    ExpectError<FormatError>([&] { LoadWrgbdCrop(depth, two); }, files.colour, "PNG");
    WriteText(files.depth, "\x89PNG\r\n\x1a\n not a png either");
    ExpectError<FormatError>([&] { LoadWrgbdCrop(depth, two); }, files.depth, "PNG");
    WrgbdCropParams three;
    three.decode_threads = 3;
    EXPECT_THROW(three.Validate(), InvalidArgument);
}

TEST(WrgbdCrop, DepthBandDropsTheBackground) {
    const fs::path depth = OE3D_DATA_OR_SKIP(kBottle);
    EXPECT_EQ(LoadWrgbdCrop(depth).size(), 5595u);
    // Central depth: 682 mm, the lower median of the 1011 valid pixels of the crop's middle
    // half (u in 18..53, v in 44..131); within 150 mm of it: 4381 pixels.
    WrgbdCropParams band;
    band.depth_band = 0.15f;
    const PointCloud cloud = LoadWrgbdCrop(depth, band);
    EXPECT_EQ(cloud.size(), 4381u);
    for (const auto& p : cloud.points) EXPECT_LE(std::abs(p.z() - 0.682f), 0.15f + 1e-6f);
}

TEST(WrgbdCrop, InterlacedAndNonInterlacedDepthReadAlike) {
    TempDir dir;
    const int w = 40, h = 30;
    std::vector<std::uint16_t> depth(w * h), colour(w * h * 3, 7);
    for (int i = 0; i < w * h; ++i)
        depth[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(i % 7 == 0 ? 0 : 500 + i);
    testing::WritePng(dir / "a_depthcrop.png", w, h, 1, 16, depth);
    testing::WritePng(dir / "b_depthcrop.png", w, h, 1, 16, depth, /*interlaced=*/true);
    for (const char* stem : {"a", "b"}) {
        testing::WritePng(dir / (std::string(stem) + "_crop.png"), w, h, 3, 8, colour);
        WriteText(dir / (std::string(stem) + "_loc.txt"), "10,20\n");
    }
    const PointCloud a = LoadCloud(dir / "a_depthcrop.png");
    const PointCloud b = LoadCloud(dir / "b_depthcrop.png");
    EXPECT_EQ(a.points, b.points);
    const std::size_t expected = static_cast<std::size_t>(w * h) - (w * h + 6) / 7;
    EXPECT_EQ(a.size(), expected);
    // Crop pixel (1, 0) is frame pixel (11, 20) with depth 501 mm.
    EXPECT_EQ(a.pixel[0], 1);
    EXPECT_FLOAT_EQ(a.points[0].z(), 0.501f);
    EXPECT_FLOAT_EQ(a.points[0].x(), (11.0f - 320.0f) * 0.501f / 570.3f);
    EXPECT_EQ(a.colours[0], (std::array<std::uint8_t, 3>{7, 7, 7}));
}

// The geometry of the distribution's lint_roller_1_1_40: a 53 x 185 crop at (153, 303), its
// last 8 rows past the 480-row frame. Every pixel has a depth (600 + v mm, v the crop row).
TEST(WrgbdCrop, ACropPastTheFrameEdgeReads) {
    TempDir dir;
    const int w = 53, h = 185;
    std::vector<std::uint16_t> depth(w * h), colour(w * h * 3, 50);
    for (int v = 0; v < h; ++v) {
        for (int u = 0; u < w; ++u)
            depth[static_cast<std::size_t>(v * w + u)] = static_cast<std::uint16_t>(600 + v);
    }
    testing::WritePng(dir / "v_depthcrop.png", w, h, 1, 16, depth);
    testing::WritePng(dir / "v_crop.png", w, h, 3, 8, colour);
    WriteText(dir / "v_loc.txt", "153,303\n");
    const PointCloud cloud = LoadWrgbdCrop(dir / "v_depthcrop.png");
    ASSERT_EQ(cloud.size(), static_cast<std::size_t>(w * h));
    EXPECT_EQ(cloud.width, w);
    EXPECT_EQ(cloud.height, h);
    // The last pixel, crop (52, 184), is frame pixel (205, 487), 8 rows below the frame's last:
    // Z = 0.784 m, X = (205 - 320) * 0.784 / 570.3 = -0.158092232, Y = (487 - 240) * 0.784 /
    // 570.3 = 0.339554620.
    const std::size_t last = cloud.size() - 1;
    EXPECT_EQ(cloud.pixel[last], 184 * w + 52);
    EXPECT_EQ(cloud.image_coords[last], Eigen::Vector2i(205, 487));
    EXPECT_FLOAT_EQ(cloud.points[last].z(), 0.784f);
    EXPECT_NEAR(cloud.points[last].x(), -0.158092232, 1e-7);
    EXPECT_NEAR(cloud.points[last].y(), 0.339554620, 1e-7);
    // And past the right edge: corner (620, 10), crop column 52 is frame column 672.
    WriteText(dir / "v_loc.txt", "620,10");
    const PointCloud right = LoadWrgbdCrop(dir / "v_depthcrop.png");
    ASSERT_EQ(right.size(), cloud.size());
    EXPECT_EQ(right.image_coords[last], Eigen::Vector2i(672, 194));
    EXPECT_NEAR(right.points[last].x(), (672.0 - 320.0) * 0.784 / 570.3, 1e-7);
    EXPECT_NEAR(right.points[last].y(), (194.0 - 240.0) * 0.784 / 570.3, 1e-7);
}

// Crops that are inconsistent in themselves stay one-line errors naming the file: companion
// PNGs of another size, a negative corner, a corner outside the frame, a crop larger than it.
TEST(WrgbdCropBadInput, InconsistentCropsAreOneLineErrors) {
    TempDir dir;
    const int w = 53, h = 185;
    const fs::path depth = dir / "v_depthcrop.png";
    const WrgbdCropFiles files = WrgbdCropFilesOf(depth);
    testing::WritePng(files.depth, w, h, 1, 16, std::vector<std::uint16_t>(w * h, 700));
    testing::WritePng(files.colour, w, h, 3, 8, std::vector<std::uint16_t>(w * h * 3, 50));
    WriteText(files.loc, "153,303");
    const auto load = [&] { LoadWrgbdCrop(depth); };
    ASSERT_EQ(LoadWrgbdCrop(depth).size(), static_cast<std::size_t>(w * h));

    testing::WritePng(files.colour, w, h - 8, 3, 8, std::vector<std::uint16_t>(w * (h - 8) * 3));
    ExpectError<FormatError>(load, files.colour,
                             "colour crop of 53 x 177 pixels, the depth crop has 53 x 185");
    testing::WritePng(files.colour, w, h, 3, 8, std::vector<std::uint16_t>(w * h * 3, 50));
    testing::WritePng(files.mask, w + 1, h, 1, 8, std::vector<std::uint16_t>((w + 1) * h, 1));
    ExpectError<FormatError>(load, files.mask, "mask of 54 x 185 pixels");
    fs::remove(files.mask);

    for (const char* text : {"-1,303", "153,-8"}) {
        WriteText(files.loc, text);
        ExpectError<FormatError>(load, files.loc, "expected 'x,y'");
    }
    WriteText(files.loc, "153,480");
    ExpectError<FormatError>(load, files.loc, "corner (153, 480) is outside the 640 x 480 frame");
    WriteText(files.loc, "9999,303");
    ExpectError<FormatError>(load, files.loc, "is outside the 640 x 480 frame");
    WriteText(files.loc, "0,0");
    WrgbdCropParams small;
    small.frame_height = 184;
    ExpectError<FormatError>([&] { LoadWrgbdCrop(depth, small); }, files.depth,
                             "a crop of 53 x 185 pixels is larger than the 640 x 184 frame");
    testing::WritePng(files.depth, 641, 1, 1, 16, std::vector<std::uint16_t>(641, 700));
    testing::WritePng(files.colour, 641, 1, 3, 8, std::vector<std::uint16_t>(641 * 3, 50));
    ExpectError<FormatError>(load, files.depth, "larger than the 640 x 480 frame");
}

TEST(WrgbdCropBadInput, OneLineErrorsNamingTheFile) {
    const fs::path source = OE3D_DATA_OR_SKIP(kBall1);
    TempDir dir;
    const fs::path depth = CopyView(source, dir.path());
    const WrgbdCropFiles files = WrgbdCropFilesOf(depth);
    const auto load = [&] { LoadWrgbdCrop(depth); };
    ASSERT_EQ(LoadWrgbdCrop(depth).size(), 2364u);

    for (const char* text : {"", "290", "290;292", "a,b", "-1,2", "1,2,3", "290, 292 x", "2.5,3",
                             ",292", "1,,2", "99999999999,1"}) {
        SCOPED_TRACE(text);
        WriteText(files.loc, text);
        ExpectError<FormatError>(load, files.loc, "expected 'x,y'");
    }
    for (const char* text : {"290,292", " 290 , 292 \r\n",
                             "\xEF\xBB\xBF"
                             "290,292\n"}) {
        WriteText(files.loc, text);
        EXPECT_EQ(LoadWrgbdCrop(depth).size(), 2364u) << text;
    }
    WriteText(files.loc, "640, 292");
    ExpectError<FormatError>(load, files.loc, "corner (640, 292) is outside the 640 x 480 frame");
    WriteText(files.loc, "290, 480");
    ExpectError<FormatError>(load, files.loc, "is outside the 640 x 480 frame");
    WriteText(files.loc, "600, 424");  // past the right and bottom edges: reads
    EXPECT_EQ(LoadWrgbdCrop(depth).size(), 2364u);
    fs::remove(files.loc);
    ExpectError<IoError>(load, files.loc, "no such file");
    WriteText(files.loc, "290, 292");

    // Depth crops that are not 16-bit grey, corrupt, or without a valid pixel.
    const fs::path kept = dir / "kept.png";
    fs::copy_file(files.depth, kept);
    testing::WritePng(files.depth, 60, 57, 1, 8, std::vector<std::uint16_t>(60 * 57, 200));
    ExpectError<FormatError>(load, files.depth,
                             "must be a 16-bit grey PNG, this one is 8-bit grey");
    testing::WritePng(files.depth, 60, 57, 3, 16, std::vector<std::uint16_t>(60 * 57 * 3, 800));
    ExpectError<FormatError>(load, files.depth, "this one is 16-bit RGB");
    testing::WritePng(files.depth, 60, 57, 1, 16, std::vector<std::uint16_t>(60 * 57, 0));
    ExpectError<FormatError>(load, files.depth, "no valid depth pixel (every depth is 0)");
    WriteText(files.depth, "P5 not a png\n");
    ExpectError<FormatError>(load, files.depth, "not a PNG file");
    {
        std::ifstream in(kept, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        WriteText(files.depth, bytes.substr(0, bytes.size() / 2));  // truncated image data
        ExpectError<FormatError>(load, files.depth, "PNG:");
        bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x55);  // bad CRC
        WriteText(files.depth, bytes);
        ExpectError<FormatError>(load, files.depth, "PNG:");
    }
    fs::copy_file(kept, files.depth, fs::copy_options::overwrite_existing);

    // The colour crop: another size, missing.
    fs::rename(files.colour, dir / "colour.png");
    ExpectError<IoError>(load, files.colour, "no such file");
    testing::WritePng(files.colour, 60, 56, 3, 8, std::vector<std::uint16_t>(60 * 56 * 3, 9));
    ExpectError<FormatError>(load, files.colour, "colour crop of 60 x 56 pixels");
    // A grey colour crop is accepted (grey points).
    testing::WritePng(files.colour, 60, 57, 1, 8, std::vector<std::uint16_t>(60 * 57, 9));
    EXPECT_EQ(LoadWrgbdCrop(depth).colours[0], (std::array<std::uint8_t, 3>{9, 9, 9}));

    EXPECT_THROW(WrgbdCropFilesOf(dir / "x_crop.png"), InvalidInput);
    EXPECT_THROW(LoadWrgbdCrop(dir / "x.png"), InvalidInput);
    ExpectError<IoError>([&] { LoadWrgbdCrop(dir / "absent_depthcrop.png"); },
                         dir / "absent_depthcrop.png", "no such file");
}

TEST(WrgbdCrop, LoadCloudDispatchesOnTheDepthCropName) {
    EXPECT_TRUE(IsCloudFile("a/ball_1_1_2_depthcrop.png"));
    EXPECT_TRUE(IsCloudFile("a/BALL_1_1_2_DEPTHCROP.PNG"));
    EXPECT_FALSE(IsCloudFile("a/ball_1_1_2_crop.png"));
    EXPECT_FALSE(IsCloudFile("a/ball_1_1_2_maskcrop.png"));
    EXPECT_FALSE(IsCloudFile("a/_depthcrop.png"));  // no view name
    EXPECT_FALSE(IsCloudFile("a/photo.png"));
    const fs::path depth = OE3D_DATA_OR_SKIP(kBall1);
    EXPECT_EQ(LoadCloud(depth).points, LoadWrgbdCrop(depth).points);
    const auto inputs = CloudInputs(depth);
    ASSERT_EQ(inputs.size(), 3u);  // no mask in the fixture
    EXPECT_EQ(inputs[1].filename(), "ball_1_1_2_crop.png");
    EXPECT_EQ(inputs[2].filename(), "ball_1_1_2_loc.txt");
    EXPECT_EQ(CloudInputs("x/y.pcd"), std::vector<fs::path>{"x/y.pcd"});
    EXPECT_THROW(CloudInputs("x/y.png"), InvalidInput);
}

TEST(WrgbdCrop, SavedAsPcdReadsBackTheSamePoints) {
    const fs::path depth = OE3D_DATA_OR_SKIP(kBall1);
    TempDir dir;
    const PointCloud cloud = LoadWrgbdCrop(depth);
    SavePcd(dir / "view.pcd", cloud);
    const PointCloud back = LoadCloud(dir / "view.pcd");
    EXPECT_EQ(back.points, cloud.points);
    EXPECT_EQ(back.colours, cloud.colours);
    EXPECT_EQ(back.pixel, cloud.pixel);
    EXPECT_EQ(back.image_coords, cloud.image_coords);
}

TEST(WrgbdCropDataset, FixtureLayoutGivesObjectsAsInstances) {
    const Dataset dataset = LoadDataset(OE3D_DATA_OR_SKIP("fixtures/wrgbd_crops"));
    EXPECT_EQ(dataset.categories, (std::vector<std::string>{"ball", "spray", "water_bottle"}));
    ASSERT_EQ(dataset.views.size(), 5u);
    EXPECT_TRUE(dataset.has_instances());
    std::vector<std::string> relatives, instances;
    for (const auto& view : dataset.views) {
        relatives.push_back(view.relative);
        instances.push_back(view.instance);
    }
    std::vector<std::string> expected;
    for (const FixtureView& view : kViews) expected.push_back(view.relative);
    EXPECT_EQ(relatives, expected);  // only the depth crops; natural order
    EXPECT_EQ(instances, (std::vector<std::string>{"ball_1", "ball_2", "spray_1", "spray_3",
                                                   "water_bottle_2"}));
    EXPECT_EQ(dataset.views[4].category, 2);
}

TEST(WrgbdCropDataset, MixedFoldersOfPcdAndCrops) {
    const fs::path source = OE3D_DATA_OR_SKIP(kBall1);
    TempDir dir;
    CopyView(source, dir / "ball" / "ball_1");
    SavePcd(dir / "ball" / "ball_1" / "ball_1_1_3.pcd", LoadWrgbdCrop(source));
    PointCloud cup;
    cup.points = {{0, 0, 1}, {0, 0.1f, 1}, {0.1f, 0, 1}};
    cup.width = 3;
    fs::create_directories(dir / "cup" / "cup_7");
    SavePcd(dir / "cup" / "cup_7" / "cup_7_1_1.pcd", cup);
    const Dataset dataset = LoadDataset(dir.path());
    EXPECT_EQ(dataset.categories, (std::vector<std::string>{"ball", "cup"}));
    ASSERT_EQ(dataset.views.size(), 3u);
    EXPECT_EQ(dataset.views[0].relative, "ball/ball_1/ball_1_1_2_depthcrop.png");
    EXPECT_EQ(dataset.views[1].relative, "ball/ball_1/ball_1_1_3.pcd");
    EXPECT_EQ(dataset.views[2].instance, "cup_7");
    for (const auto& view : dataset.views) EXPECT_FALSE(LoadCloud(view.path).empty());
    std::ofstream(dir / "pool.txt")
        << "ball/ball_1/ball_1_1_2_depthcrop.png\ncup/cup_7/cup_7_1_1.pcd\n";
    const Dataset list = LoadViewList(dir / "pool.txt");
    EXPECT_EQ(list.views[0].instance, "ball_1");

    const Dataset without = WithoutViews(dataset, {"cup/cup_7/cup_7_1_1.pcd"});
    EXPECT_EQ(without.categories, std::vector<std::string>{"ball"});
    EXPECT_EQ(without.views.size(), 2u);
    const Dataset without_ball = WithoutViews(
        dataset, {"ball/ball_1/ball_1_1_2_depthcrop.png", "ball/ball_1/ball_1_1_3.pcd"});
    EXPECT_EQ(without_ball.categories, std::vector<std::string>{"cup"});
    ASSERT_EQ(without_ball.views.size(), 1u);
    EXPECT_EQ(without_ball.views[0].category, 0);
}

}  // namespace
}  // namespace oe3d::io
