// PNG encoding with libpng for tests, benchmarks and fuzzer seeds (header-only; link PNG::PNG):
// masks, depth crops of other bit depths, synthetic crop views. The library itself only reads
// PNG (src/io/png_image.h).
#pragma once

#include <png.h>

#include <csetjmp>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace oe3d::testing {

namespace png_writer_detail {

inline void OnWrite(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + length);
}
inline void OnFlush(png_structp) {}

// The setjmp frame: no locals with destructors.
inline bool Write(png_structp png, png_infop info, int width, int height, int bit_depth,
                  int colour_type, bool interlaced, png_bytepp rows) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
                 bit_depth, colour_type, interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (bit_depth == 16) png_set_swap(png);  // rows hold host-order (little-endian) samples
    png_write_image(png, rows);
    png_write_end(png, nullptr);
    return true;
}

}  // namespace png_writer_detail

// Encodes `samples` (row-major, `channels` per pixel: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA;
// values 0..255 for 8-bit, 0..65535 for 16-bit) as a PNG. Dim: (height * width * channels).
inline std::vector<std::uint8_t> EncodePng(int width, int height, int channels, int bit_depth,
                                           std::span<const std::uint16_t> samples,
                                           bool interlaced = false) {
    const std::size_t row_samples = static_cast<std::size_t>(width) * channels;
    if (samples.size() != row_samples * static_cast<std::size_t>(height) ||
        (bit_depth != 8 && bit_depth != 16) || channels < 1 || channels > 4) {
        throw std::invalid_argument("EncodePng: inconsistent image");
    }
    const int colour_type = channels == 1   ? PNG_COLOR_TYPE_GRAY
                            : channels == 2 ? PNG_COLOR_TYPE_GRAY_ALPHA
                            : channels == 3 ? PNG_COLOR_TYPE_RGB
                                            : PNG_COLOR_TYPE_RGB_ALPHA;
    const std::size_t bytes_per_sample = static_cast<std::size_t>(bit_depth / 8);
    std::vector<std::uint8_t> pixels(samples.size() * bytes_per_sample);
    for (std::size_t i = 0; i < samples.size(); ++i) {
        if (bit_depth == 8) {
            pixels[i] = static_cast<std::uint8_t>(samples[i]);
        } else {
            pixels[2 * i] = static_cast<std::uint8_t>(samples[i] & 0xff);
            pixels[2 * i + 1] = static_cast<std::uint8_t>(samples[i] >> 8);
        }
    }
    std::vector<png_bytep> rows(static_cast<std::size_t>(height));
    for (std::size_t y = 0; y < rows.size(); ++y) {
        rows[y] = pixels.data() + y * row_samples * bytes_per_sample;
    }
    std::vector<std::uint8_t> out;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
    bool ok = info != nullptr;
    if (ok) {
        png_set_write_fn(png, &out, png_writer_detail::OnWrite, png_writer_detail::OnFlush);
        ok = png_writer_detail::Write(png, info, width, height, bit_depth, colour_type, interlaced,
                                      rows.data());
    }
    png_destroy_write_struct(png != nullptr ? &png : nullptr, info != nullptr ? &info : nullptr);
    if (!ok) throw std::runtime_error("EncodePng: libpng failed");
    return out;
}

inline void WriteBytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

inline void WritePng(const std::filesystem::path& path, int width, int height, int channels,
                     int bit_depth, std::span<const std::uint16_t> samples,
                     bool interlaced = false) {
    WriteBytes(path, EncodePng(width, height, channels, bit_depth, samples, interlaced));
}

}  // namespace oe3d::testing
