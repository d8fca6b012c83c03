#include "texture_image.h"

// jpeglib.h needs size_t and FILE declared before it.
#include <jpeglib.h>
#include <cstddef>
#include <cstdio>

#include <csetjmp>
#include <cstring>
#include <memory>
#include <vector>

#include "oe3d/core/error.h"
#include "png_image.h"

namespace oe3d::io::detail {
namespace {

// More scans than this in a progressive JPEG is refused: each scan passes over the whole image,
// so a small file of many scans could otherwise take minutes (libjpeg-turbo's own advice).
constexpr int kMaxJpegScans = 500;

std::string Size(long width, long height) {
    return std::to_string(width) + " x " + std::to_string(height);
}

void CheckSize(long width, long height, const std::string& name, const char* format) {
    if (width <= 0 || height <= 0 || width > kMaxTextureSide || height > kMaxTextureSide) {
        throw FormatError(name + ": " + format + " of " + Size(width, height) +
                          " pixels (a texture has 1 to " + std::to_string(kMaxTextureSide) +
                          " pixels a side)");
    }
}

Texture DecodePng(std::span<const std::uint8_t> bytes, const std::string& name) {
    PngDecoder decoder(bytes, name);
    CheckSize(decoder.header().width, decoder.header().height, name, "PNG");
    const PngPixels pixels = decoder.Decode();
    Texture texture;
    texture.name = name;
    texture.width = pixels.width;
    texture.height = pixels.height;
    texture.rgb.resize(static_cast<std::size_t>(pixels.width) *
                       static_cast<std::size_t>(pixels.height) * 3);
    const int shift = pixels.bit_depth == 16 ? 8 : 0;
    std::uint8_t* out = texture.rgb.data();
    for (int y = 0; y < pixels.height; ++y) {
        const std::uint8_t* row = pixels.Row(y);
        for (int x = 0; x < pixels.width; ++x) {
            for (int k = 0; k < 3; ++k) {
                const int channel = pixels.channels == 1 ? 0 : k;
                *out++ = static_cast<std::uint8_t>(pixels.Sample(row, x, channel) >> shift);
            }
        }
    }
    return texture;
}

// libjpeg's state and the last message. Trivially destructible: libjpeg's errors longjmp out of
// its own frames into the setjmp frames below.
struct JpegReader {
    jpeg_decompress_struct info;
    jpeg_error_mgr errors;
    jpeg_progress_mgr progress;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX] = "unknown error";
    bool created = false;
};

struct JpegReaderDeleter {
    void operator()(JpegReader* reader) const {
        if (reader->created) jpeg_destroy_decompress(&reader->info);
        delete reader;
    }
};

[[noreturn]] void JpegFail(j_common_ptr common) {
    auto* reader = static_cast<JpegReader*>(common->client_data);
    (*common->err->format_message)(common, reader->message);
    std::longjmp(reader->jump, 1);
}

// Level -1 is a warning (corrupt or truncated data): an error here. Other levels are traces.
void OnJpegMessage(j_common_ptr common, int level) {
    if (level < 0) JpegFail(common);
}

void OnJpegProgress(j_common_ptr common) {
    if (!common->is_decompressor) return;
    const auto* info = reinterpret_cast<j_decompress_ptr>(common);
    if (info->input_scan_number > kMaxJpegScans) {
        auto* reader = static_cast<JpegReader*>(common->client_data);
        std::snprintf(reader->message, sizeof(reader->message), "more than %d scans",
                      kMaxJpegScans);
        std::longjmp(reader->jump, 1);
    }
}

// The setjmp frames: nothing in them has a destructor.
bool ReadJpegHeader(JpegReader* reader, const std::uint8_t* data, std::size_t size) {
    if (setjmp(reader->jump)) return false;
    jpeg_decompress_struct& info = reader->info;
    jpeg_mem_src(&info, data, static_cast<unsigned long>(size));
    jpeg_read_header(&info, TRUE);
    const bool cmyk = info.jpeg_color_space == JCS_CMYK || info.jpeg_color_space == JCS_YCCK;
    info.out_color_space = cmyk ? JCS_CMYK : JCS_RGB;
    return true;
}

bool ReadJpegRows(JpegReader* reader, std::uint8_t* out, std::size_t row_bytes) {
    if (setjmp(reader->jump)) return false;
    jpeg_decompress_struct& info = reader->info;
    jpeg_start_decompress(&info);
    const int components = info.out_color_space == JCS_CMYK ? 4 : 3;
    if (info.output_components != components ||
        static_cast<std::size_t>(info.output_width) * static_cast<std::size_t>(components) !=
            row_bytes) {
        std::snprintf(reader->message, sizeof(reader->message),
                      "unexpected output layout (%d components)", info.output_components);
        return false;
    }
    while (info.output_scanline < info.output_height) {
        JSAMPROW row = out + static_cast<std::size_t>(info.output_scanline) * row_bytes;
        jpeg_read_scanlines(&info, &row, 1);
    }
    jpeg_finish_decompress(&info);
    return true;
}

Texture DecodeJpeg(std::span<const std::uint8_t> bytes, const std::string& name) {
    std::unique_ptr<JpegReader, JpegReaderDeleter> reader(new JpegReader);
    auto fail = [&]() -> void {
        throw FormatError(name + ": JPEG: " + std::string(reader->message));
    };
    jpeg_decompress_struct& info = reader->info;
    info.err = jpeg_std_error(&reader->errors);
    reader->errors.error_exit = JpegFail;
    reader->errors.emit_message = OnJpegMessage;
    info.client_data = reader.get();
    jpeg_create_decompress(&info);
    reader->created = true;
    reader->progress.progress_monitor = OnJpegProgress;
    info.progress = &reader->progress;
    if (!ReadJpegHeader(reader.get(), bytes.data(), bytes.size())) fail();
    CheckSize(static_cast<long>(info.image_width), static_cast<long>(info.image_height), name,
              "JPEG");
    const bool cmyk = info.out_color_space == JCS_CMYK;
    const std::size_t width = info.image_width, height = info.image_height;
    const std::size_t row_bytes = width * (cmyk ? 4 : 3);
    std::vector<std::uint8_t> samples(row_bytes * height);
    if (!ReadJpegRows(reader.get(), samples.data(), row_bytes)) fail();

    Texture texture;
    texture.name = name;
    texture.width = static_cast<int>(width);
    texture.height = static_cast<int>(height);
    if (!cmyk) {
        texture.rgb = std::move(samples);
        return texture;
    }
    // Adobe's CMYK JPEGs store the inks inverted (255 = no ink); others store them as they are.
    const bool inverted = info.saw_Adobe_marker != 0;
    texture.rgb.resize(width * height * 3);
    for (std::size_t i = 0; i < width * height; ++i) {
        const std::uint8_t* cmyk_pixel = samples.data() + 4 * i;
        const int k = inverted ? cmyk_pixel[3] : 255 - cmyk_pixel[3];
        for (int c = 0; c < 3; ++c) {
            const int ink = inverted ? cmyk_pixel[c] : 255 - cmyk_pixel[c];
            texture.rgb[3 * i + c] = static_cast<std::uint8_t>((ink * k + 127) / 255);
        }
    }
    return texture;
}

}  // namespace

Texture DecodeTexture(std::span<const std::uint8_t> bytes, const std::string& name) {
    static constexpr std::uint8_t kPng[] = {0x89, 'P', 'N', 'G'};
    static constexpr std::uint8_t kJpeg[] = {0xff, 0xd8, 0xff};
    if (bytes.size() >= sizeof(kPng) && std::memcmp(bytes.data(), kPng, sizeof(kPng)) == 0) {
        return DecodePng(bytes, name);
    }
    if (bytes.size() >= sizeof(kJpeg) && std::memcmp(bytes.data(), kJpeg, sizeof(kJpeg)) == 0) {
        return DecodeJpeg(bytes, name);
    }
    throw FormatError(name + ": not a PNG or JPEG image");
}

}  // namespace oe3d::io::detail
