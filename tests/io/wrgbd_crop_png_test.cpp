// The crop reader's PNG decoding (src/io/png_image.cpp) on synthetic crops written here with
// libpng in every layout and every encoder setting that changes the bytes: bit depths 8 and 16
// (and 4-bit grey, palettes, Adam7, which libpng decodes), grey, grey + alpha, RGB, RGBA, each
// of the five row filters alone and libpng's adaptive choice, compression levels 0 (stored
// blocks), 1 and 9, many small IDAT chunks, a zlib window below 32 KiB, crops of one row and of
// one column. The expected points and colours come from the samples written, never from a
// decoder: depth d gives Z = d / 1000 exactly (distinct d, distinct Z), colours their top byte.
// Corrupt image data after a valid header gives libpng's one-line error.
#include <png.h>
#include <zlib.h>

#include <gtest/gtest.h>

#include <csetjmp>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/io/wrgbd_crop.h"

namespace oe3d::io {
namespace {

struct Encoding {
    int filters = PNG_ALL_FILTERS;  // PNG_FILTER_NONE ... PNG_FILTER_PAETH, or all (adaptive)
    int level = 6;                  // zlib compression level
    int window_bits = 15;           // zlib window: 8..15
    std::size_t idat_bytes = 8192;  // libpng's compression buffer = the IDAT chunk size
    bool interlaced = false;
};

void OnWrite(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + length);
}
void OnFlush(png_structp) {}

// The setjmp frame: no locals with destructors.
bool Write(png_structp png, png_infop info, int width, int height, int bit_depth, int colour_type,
           const Encoding& encoding, png_bytepp rows, png_colorp palette) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
                 bit_depth, colour_type,
                 encoding.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (palette != nullptr) png_set_PLTE(png, info, palette, 256);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, encoding.filters);
    png_set_compression_level(png, encoding.level);
    png_set_compression_window_bits(png, encoding.window_bits);
    png_set_compression_buffer_size(png, encoding.idat_bytes);
    png_write_info(png, info);
    png_write_image(png, rows);
    png_write_end(png, nullptr);
    return true;
}

// Encodes `samples` (row-major; `channels` per pixel; big-endian 16-bit in the file) as a PNG
// of `colour_type`. Palette images take 8-bit indices and the palette index i -> (i, 255 - i,
// i / 2); 4-bit grey takes values 0..15.
std::vector<std::uint8_t> Encode(int width, int height, int colour_type, int bit_depth,
                                 const std::vector<std::uint16_t>& samples,
                                 const Encoding& encoding) {
    const std::size_t count = samples.size();
    std::vector<std::uint8_t> bytes;
    if (bit_depth == 16) {
        for (const std::uint16_t s : samples) {
            bytes.push_back(static_cast<std::uint8_t>(s >> 8));
            bytes.push_back(static_cast<std::uint8_t>(s & 0xff));
        }
    } else if (bit_depth == 8) {
        for (const std::uint16_t s : samples) bytes.push_back(static_cast<std::uint8_t>(s));
    } else {  // 4-bit grey, two pixels a byte, rows padded to a byte
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; x += 2) {
                const std::size_t i = static_cast<std::size_t>(y * width + x);
                const int high = samples[i] & 0xf;
                const int low = x + 1 < width ? samples[i + 1] & 0xf : 0;
                bytes.push_back(static_cast<std::uint8_t>((high << 4) | low));
            }
        }
    }
    const std::size_t row_bytes = bytes.size() / static_cast<std::size_t>(height);
    EXPECT_EQ(row_bytes * static_cast<std::size_t>(height), bytes.size()) << count;
    std::vector<png_bytep> rows(static_cast<std::size_t>(height));
    for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = bytes.data() + y * row_bytes;
    std::vector<png_color> palette(256);
    for (int i = 0; i < 256; ++i) {
        palette[static_cast<std::size_t>(i)] = {
            static_cast<png_byte>(i), static_cast<png_byte>(255 - i), static_cast<png_byte>(i / 2)};
    }
    std::vector<std::uint8_t> out;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
    bool ok = info != nullptr;
    if (ok) {
        png_set_write_fn(png, &out, OnWrite, OnFlush);
        ok = Write(png, info, width, height, bit_depth, colour_type, encoding, rows.data(),
                   colour_type == PNG_COLOR_TYPE_PALETTE ? palette.data() : nullptr);
    }
    png_destroy_write_struct(png != nullptr ? &png : nullptr, info != nullptr ? &info : nullptr);
    EXPECT_TRUE(ok) << "libpng could not write the test image";
    return out;
}

// A depth crop of distinct-enough depths with about one pixel in five 0 (no measurement) and
// values over the whole 16-bit range (both bytes vary, so every filter sees carries).
std::vector<std::uint16_t> Depths(int width, int height, std::mt19937& random) {
    std::vector<std::uint16_t> depth(static_cast<std::size_t>(width * height));
    std::uniform_int_distribution<int> any(1, 65535), smooth(-40, 40), pick(0, 9);
    int previous = 800;
    for (auto& d : depth) {
        const int choice = pick(random);
        if (choice < 2) {
            d = 0;
        } else if (choice < 4) {
            d = static_cast<std::uint16_t>(any(random));
        } else {
            previous = std::clamp(previous + smooth(random), 1, 65535);
            d = static_cast<std::uint16_t>(previous);
        }
    }
    return depth;
}

std::vector<std::uint16_t> Random(std::size_t count, int max, std::mt19937& random) {
    std::uniform_int_distribution<int> value(0, max);
    std::vector<std::uint16_t> out(count);
    for (auto& v : out) v = static_cast<std::uint16_t>(value(random));
    return out;
}

struct Layout {
    const char* name;
    int colour_type;
    int bit_depth;
    int channels;  // samples per pixel in the file (palette: 1 index)
};

const Layout kLayouts[] = {
    {"grey 8", PNG_COLOR_TYPE_GRAY, 8, 1},
    {"grey 16", PNG_COLOR_TYPE_GRAY, 16, 1},
    {"grey 4", PNG_COLOR_TYPE_GRAY, 4, 1},
    {"grey + alpha 8", PNG_COLOR_TYPE_GRAY_ALPHA, 8, 2},
    {"grey + alpha 16", PNG_COLOR_TYPE_GRAY_ALPHA, 16, 2},
    {"RGB 8", PNG_COLOR_TYPE_RGB, 8, 3},
    {"RGB 16", PNG_COLOR_TYPE_RGB, 16, 3},
    {"RGBA 8", PNG_COLOR_TYPE_RGB_ALPHA, 8, 4},
    {"RGBA 16", PNG_COLOR_TYPE_RGB_ALPHA, 16, 4},
    {"palette 8", PNG_COLOR_TYPE_PALETTE, 8, 1},
};

// The RGB a colour crop's pixel gives: the top byte of 16-bit samples, grey as R = G = B,
// palette entries, 4-bit grey scaled to 8 bits (v * 17), alpha ignored.
std::array<std::uint8_t, 3> ExpectedColour(const Layout& layout,
                                           const std::vector<std::uint16_t>& samples,
                                           std::size_t pixel) {
    const std::size_t at = pixel * static_cast<std::size_t>(layout.channels);
    const auto byte = [&](std::size_t k) {
        const std::uint16_t s = samples[at + k];
        if (layout.bit_depth == 16) return static_cast<std::uint8_t>(s >> 8);
        if (layout.bit_depth == 4) return static_cast<std::uint8_t>(s * 17);
        return static_cast<std::uint8_t>(s);
    };
    if (layout.colour_type == PNG_COLOR_TYPE_PALETTE) {
        const auto i = static_cast<std::uint8_t>(samples[at]);
        return {i, static_cast<std::uint8_t>(255 - i), static_cast<std::uint8_t>(i / 2)};
    }
    if (layout.channels <= 2) return {byte(0), byte(0), byte(0)};
    return {byte(0), byte(1), byte(2)};
}

const std::vector<std::uint8_t> kLoc = {'3', '0', ',', '2', '0'};

WrgbdCropFiles Names() {
    return {"synthetic_depthcrop.png", "synthetic_crop.png", "synthetic_maskcrop.png",
            "synthetic_loc.txt"};
}

// Reads a crop from its encoded files and checks every point and colour against the samples.
void ExpectCrop(int width, int height, const std::vector<std::uint16_t>& depth,
                const std::vector<std::uint8_t>& depth_png, const Layout& layout,
                const std::vector<std::uint16_t>& colour,
                const std::vector<std::uint8_t>& colour_png) {
    const WrgbdCropBytes bytes{depth_png, colour_png, kLoc, std::nullopt, Names()};
    const PointCloud cloud = ParseWrgbdCrop(bytes);
    std::size_t j = 0;
    for (std::size_t p = 0; p < depth.size(); ++p) {
        if (depth[p] == 0) continue;
        ASSERT_LT(j, cloud.size());
        const int u = static_cast<int>(p) % width, v = static_cast<int>(p) / width;
        ASSERT_EQ(cloud.image_coords[j], Eigen::Vector2i(30 + u, 20 + v));  // kLoc's corner
        EXPECT_EQ(cloud.points[j].z(), static_cast<float>(depth[p]) / 1000.0f) << "pixel " << p;
        EXPECT_EQ(cloud.colours[j], ExpectedColour(layout, colour, p)) << "pixel " << p;
        ++j;
    }
    EXPECT_EQ(j, cloud.size());
    if (height > 1) {  // organized as the crop; a one-row crop is a plain list of points
        EXPECT_EQ(cloud.width, width);
        EXPECT_EQ(cloud.height, height);
    }
}

TEST(WrgbdCropPng, EveryLayoutFilterAndCompressionDecodesToTheSamplesWritten) {
    std::mt19937 random(20261216);
    const Encoding base;
    std::vector<Encoding> encodings;
    for (const int filters : {PNG_FILTER_NONE, PNG_FILTER_SUB, PNG_FILTER_UP, PNG_FILTER_AVG,
                              PNG_FILTER_PAETH, PNG_ALL_FILTERS}) {
        Encoding e = base;
        e.filters = filters;
        encodings.push_back(e);
    }
    for (const int level : {0, 1, 9}) {
        Encoding e = base;
        e.level = level;
        encodings.push_back(e);
    }
    Encoding small_chunks = base;
    small_chunks.idat_bytes = 64;  // dozens of IDAT chunks
    encodings.push_back(small_chunks);
    Encoding small_window = base;
    small_window.window_bits = 9;  // a 512-byte window: libpng decodes it
    encodings.push_back(small_window);
    Encoding interlaced = base;
    interlaced.interlaced = true;
    encodings.push_back(interlaced);

    struct Size {
        int width, height;
    };
    for (const Size size : {Size{37, 23}, Size{1, 19}, Size{41, 1}, Size{90, 70}}) {
        const std::size_t pixels = static_cast<std::size_t>(size.width * size.height);
        for (const Layout& layout : kLayouts) {
            const int max = layout.bit_depth == 16 ? 65535 : layout.bit_depth == 8 ? 255 : 15;
            for (std::size_t e = 0; e < encodings.size(); ++e) {
                SCOPED_TRACE(std::string(layout.name) + ", encoding " + std::to_string(e) + ", " +
                             std::to_string(size.width) + " x " + std::to_string(size.height));
                const auto depth = Depths(size.width, size.height, random);
                const auto colour =
                    Random(pixels * static_cast<std::size_t>(layout.channels), max, random);
                const auto depth_png =
                    Encode(size.width, size.height, PNG_COLOR_TYPE_GRAY, 16, depth, encodings[e]);
                const auto colour_png = Encode(size.width, size.height, layout.colour_type,
                                               layout.bit_depth, colour, encodings[e]);
                ExpectCrop(size.width, size.height, depth, depth_png, layout, colour, colour_png);
            }
        }
    }
}

// A mask in any layout: a pixel is inside when any of its colour or grey samples is non-zero
// (a 16-bit one of 1: the low byte alone counts); alpha is dropped like a colour crop's.
TEST(WrgbdCropPng, MaskSamplesOfEveryLayout) {
    std::mt19937 random(7);
    const int width = 29, height = 17;
    const std::size_t pixels = static_cast<std::size_t>(width * height);
    const auto depth = Depths(width, height, random);
    const auto colour = Random(pixels * 3, 255, random);
    const Encoding encoding;
    const auto depth_png = Encode(width, height, PNG_COLOR_TYPE_GRAY, 16, depth, encoding);
    const auto colour_png = Encode(width, height, PNG_COLOR_TYPE_RGB, 8, colour, encoding);
    for (const Layout& layout : kLayouts) {
        if (layout.colour_type == PNG_COLOR_TYPE_PALETTE || layout.bit_depth == 4) continue;
        SCOPED_TRACE(layout.name);
        std::vector<std::uint16_t> mask(pixels * static_cast<std::size_t>(layout.channels), 0);
        std::vector<bool> inside(pixels, false);
        const bool alpha = (layout.colour_type & PNG_COLOR_MASK_ALPHA) != 0;
        const auto channels = static_cast<std::size_t>(layout.channels);
        const std::size_t colours = alpha ? channels - 1 : channels;
        std::uniform_int_distribution<int> pick(0, 2), any(0, layout.bit_depth == 16 ? 65535 : 255);
        std::uniform_int_distribution<std::size_t> channel(0, colours - 1);
        for (std::size_t p = 0; p < pixels; ++p) {
            if (alpha) mask[p * channels + colours] = static_cast<std::uint16_t>(any(random));
            if (pick(random) == 0) continue;
            inside[p] = true;
            mask[p * channels + channel(random)] = 1;
        }
        const auto mask_png =
            Encode(width, height, layout.colour_type, layout.bit_depth, mask, encoding);
        const WrgbdCropBytes bytes{depth_png, colour_png, kLoc,
                                   std::span<const std::uint8_t>(mask_png), Names()};
        const PointCloud cloud = ParseWrgbdCrop(bytes);
        std::size_t j = 0;
        for (std::size_t p = 0; p < pixels; ++p) {
            if (depth[p] == 0 || !inside[p]) continue;
            ASSERT_LT(j, cloud.size());
            EXPECT_EQ(cloud.pixel[j], static_cast<std::int32_t>(p));
            ++j;
        }
        EXPECT_EQ(j, cloud.size());
    }
}

// Damage after a valid header: the image data's CRC, its zlib checksum, a filter type byte,
// and data cut short. Each is libpng's one-line FormatError naming the file.
TEST(WrgbdCropPng, CorruptImageDataIsLibpngsError) {
    std::mt19937 random(11);
    const int width = 40, height = 30;
    const auto depth = Depths(width, height, random);
    const auto colour = Random(static_cast<std::size_t>(width * height * 3), 255, random);
    Encoding stored;
    stored.level = 0;  // stored blocks: a byte of the zlib data is a byte of a row
    stored.filters = PNG_FILTER_NONE;
    const auto depth_png = Encode(width, height, PNG_COLOR_TYPE_GRAY, 16, depth, stored);
    const auto colour_png = Encode(width, height, PNG_COLOR_TYPE_RGB, 8, colour, stored);
    // The first IDAT chunk: its data starts 8 bytes after its length.
    std::size_t idat = 8;
    while (std::string(colour_png.begin() + static_cast<std::ptrdiff_t>(idat) + 4,
                       colour_png.begin() + static_cast<std::ptrdiff_t>(idat) + 8) != "IDAT") {
        const std::size_t length = (std::size_t{colour_png[idat]} << 24) |
                                   (std::size_t{colour_png[idat + 1]} << 16) |
                                   (std::size_t{colour_png[idat + 2]} << 8) | colour_png[idat + 3];
        idat += 12 + length;
    }
    const std::size_t data = idat + 8;
    // The stored block: zlib header (2), block header (5), then row 0: filter type, pixels.
    const std::size_t first_filter = data + 2 + 5;

    const auto expect_error = [&](const std::vector<std::uint8_t>& bad) {
        const WrgbdCropBytes bytes{depth_png, bad, kLoc, std::nullopt, Names()};
        try {
            ParseWrgbdCrop(bytes);
            ADD_FAILURE() << "no error";
        } catch (const FormatError& error) {
            const std::string what = error.what();
            EXPECT_NE(what.find("synthetic_crop.png: PNG: "), std::string::npos) << what;
            EXPECT_EQ(what.find('\n'), std::string::npos) << what;
        }
    };
    {
        auto bad = colour_png;
        bad[first_filter + 10] ^= 0x01;  // a pixel: the CRC no longer matches
        expect_error(bad);
    }
    {
        // An unknown filter type (5) in row 1, with the Adler-32 and CRC made right again.
        auto bad = colour_png;
        const std::size_t length = (std::size_t{bad[idat]} << 24) |
                                   (std::size_t{bad[idat + 1]} << 16) |
                                   (std::size_t{bad[idat + 2]} << 8) | bad[idat + 3];
        const std::size_t raw = static_cast<std::size_t>(height) * (width * 3 + 1);
        ASSERT_EQ(bad[data + 2] & 1, 1);  // one final stored block holds every row
        ASSERT_EQ(std::size_t{bad[data + 3]} | (std::size_t{bad[data + 4]} << 8), raw);
        ASSERT_EQ(length, 2 + 5 + raw + 4);
        bad[first_filter + width * 3 + 1] = 5;
        const auto put = [&](std::size_t at, uLong value) {
            for (int k = 0; k < 4; ++k) {
                bad[at + static_cast<std::size_t>(k)] =
                    static_cast<std::uint8_t>(value >> (24 - 8 * k));
            }
        };
        put(first_filter + raw, adler32(1, bad.data() + first_filter, static_cast<uInt>(raw)));
        put(data + length, crc32(0, bad.data() + idat + 4, static_cast<uInt>(length + 4)));
        expect_error(bad);
    }
    {
        auto bad = colour_png;
        bad.resize(data + 100);  // cut inside the image data
        expect_error(bad);
    }
}

}  // namespace
}  // namespace oe3d::io
