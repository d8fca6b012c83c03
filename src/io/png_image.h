// Private to src/io: PNG decoding from memory with libpng (the Debian libpng-dev 1.6) and
// libdeflate (libdeflate-dev), for the Washington RGB-D crop reader (wrgbd_crop.h).
//
// libpng reads and checks the signature and every chunk before the image data. For the layouts
// the crops use (not interlaced, 8 or 16 bits per sample, grey, grey + alpha, RGB, RGBA) the
// image data is then inflated by libdeflate in one call and unfiltered here (SSE2, a pixel at
// a time), about 3x faster than libpng's row-at-a-time inflate and unfiltering. That path
// checks every IDAT chunk's CRC, the zlib header (a 32 KiB window, as zlib needs for
// libdeflate's distances), the Adler-32, the exact size and every filter type; on anything
// else (other layouts, any doubt about the data) libpng decodes the image from where it
// stopped, so what is accepted, the samples and the error messages are libpng's. The one
// known difference: a deflate stream with a degenerate Huffman code that zlib refuses and
// libdeflate accepts (a code-length code of one symbol: the DEFLATE specification leaves it
// open) decodes instead of failing, when its CRCs and Adler-32 are right.
//
// Decoding is in two steps so that a caller can check the image's size against what it expects
// before anything the size of the image is allocated: PngDecoder reads the header, Decode the
// pixels. libpng reports errors by longjmp; every libpng call here runs inside a setjmp frame
// holding only trivially destructible locals, and a libpng error becomes a FormatError naming
// the file (one line).
//
// Threading: one decoder per thread; decoders share nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace oe3d::io::detail {

// The file's own header, before any transformation.
struct PngHeader {
    int width = 0;
    int height = 0;
    int bit_depth = 0;    // 1, 2, 4, 8 or 16 bits per sample (per palette index for palettes)
    int colour_type = 0;  // PNG_COLOR_TYPE_*
    bool interlaced = false;

    bool Grey() const;             // grey or grey + alpha
    std::string Describe() const;  // e.g. "8-bit RGB", "16-bit grey", "4-bit palette"
};

// Decoded samples as the file holds them: row y starts at data + offset + y * stride, pixel x
// of it pixel_bytes further on each; its `channels` samples (1 grey, 3 R, G, B for colour and
// palette images) come first, bit_depth / 8 bytes each, 16-bit ones big-endian; alpha, when
// the pixel has one, comes after them and is not a channel. 8-bit and smaller images give
// values 0..255 (samples of 1, 2 and 4 bits are scaled up to 8 bits as PNG defines), 16-bit
// images 0..65535. The buffer has 8 bytes of slack after the last row.
struct PngPixels {
    int width = 0;
    int height = 0;
    int channels = 0;
    int bit_depth = 0;  // 8 or 16
    std::size_t offset = 0;
    std::size_t stride = 0;
    std::size_t pixel_bytes = 0;
    std::unique_ptr<std::uint8_t[]> data;

    const std::uint8_t* Row(int y) const {
        return data.get() + offset + static_cast<std::size_t>(y) * stride;
    }
    // Sample k of pixel x in row `row` (from Row()).
    std::uint16_t Sample(const std::uint8_t* row, int x, int k) const {
        const std::uint8_t* at = row + static_cast<std::size_t>(x) * pixel_bytes;
        if (bit_depth == 16) return static_cast<std::uint16_t>((at[2 * k] << 8) | at[2 * k + 1]);
        return at[k];
    }
};

class PngDecoder {
  public:
    // Reads the signature and the header chunks; FormatError ("<name>: not a PNG file", or
    // "<name>: PNG: <libpng's message>") when they are not a valid PNG.
    PngDecoder(std::span<const std::uint8_t> bytes, std::string name);
    PngDecoder(const PngDecoder&) = delete;
    PngDecoder& operator=(const PngDecoder&) = delete;

    const PngHeader& header() const { return header_; }

    // Decodes the image (once). FormatError for corrupt or truncated image data.
    PngPixels Decode();

    struct Reader;  // defined in png_image.cpp

  private:
    struct ReaderDeleter {
        void operator()(Reader* reader) const;  // frees libpng's structures too
    };
    [[noreturn]] void Fail() const;

    std::string name_;
    PngHeader header_;
    std::unique_ptr<Reader, ReaderDeleter> reader_;
    bool decoded_ = false;
};

}  // namespace oe3d::io::detail
