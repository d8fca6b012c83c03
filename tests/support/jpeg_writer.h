// JPEG encoding with libjpeg for tests and fuzzer seeds (header-only; link JPEG::JPEG): mesh
// textures. The library itself only reads JPEG (src/io/texture_image.h).
#pragma once

// jpeglib.h needs size_t and FILE declared before it.
#include <jpeglib.h>
#include <cstddef>
#include <cstdio>

#include <cstdint>
#include <cstdlib>
#include <span>
#include <stdexcept>
#include <vector>

namespace oe3d::testing {

struct JpegOptions {
    int quality = 95;
    bool progressive = false;
    // Samples a pixel: 1 grey, 3 RGB, 4 CMYK (stored as given, with libjpeg's Adobe marker).
    int components = 3;
    // Grey only: a progressive script of 694 scans (a DC scan, then each AC coefficient alone,
    // refined bit by bit), more than any real texture has.
    bool many_scans = false;
};

// Encodes `samples` (row-major, options.components bytes a pixel; Dim: height * width *
// components) as a JPEG. libjpeg's default error handler exits the process on an error, which
// only a programming error here could cause.
inline std::vector<std::uint8_t> EncodeJpeg(int width, int height,
                                            std::span<const std::uint8_t> samples,
                                            const JpegOptions& options = {}) {
    const int components = options.components;
    if (width <= 0 || height <= 0 || (components != 1 && components != 3 && components != 4) ||
        (options.many_scans && components != 1) ||
        samples.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                              static_cast<std::size_t>(components)) {
        throw std::invalid_argument("EncodeJpeg: inconsistent image");
    }
    jpeg_compress_struct info;
    jpeg_error_mgr errors;
    info.err = jpeg_std_error(&errors);
    jpeg_create_compress(&info);
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
    jpeg_mem_dest(&info, &buffer, &size);
    info.image_width = static_cast<JDIMENSION>(width);
    info.image_height = static_cast<JDIMENSION>(height);
    info.input_components = components;
    info.in_color_space = components == 1 ? JCS_GRAYSCALE : components == 3 ? JCS_RGB : JCS_CMYK;
    jpeg_set_defaults(&info);
    jpeg_set_quality(&info, options.quality, TRUE);
    if (options.progressive) jpeg_simple_progression(&info);
    std::vector<jpeg_scan_info> scans;
    if (options.many_scans) {
        scans.push_back({1, {0, 0, 0, 0}, 0, 0, 0, 0});
        for (int k = 1; k < 64; ++k) {
            scans.push_back({1, {0, 0, 0, 0}, k, k, 0, 10});
            for (int bit = 9; bit >= 0; --bit)
                scans.push_back({1, {0, 0, 0, 0}, k, k, bit + 1, bit});
        }
        info.scan_info = scans.data();
        info.num_scans = static_cast<int>(scans.size());
    }
    jpeg_start_compress(&info, TRUE);
    const std::size_t row_bytes = static_cast<std::size_t>(width) * components;
    while (info.next_scanline < info.image_height) {
        JSAMPROW row = const_cast<JSAMPROW>(samples.data() + info.next_scanline * row_bytes);
        jpeg_write_scanlines(&info, &row, 1);
    }
    jpeg_finish_compress(&info);
    std::vector<std::uint8_t> out(buffer, buffer + size);
    jpeg_destroy_compress(&info);
    std::free(buffer);
    return out;
}

}  // namespace oe3d::testing
