#include "png_image.h"

#include <immintrin.h>
#include <libdeflate.h>
#include <png.h>

#include <csetjmp>
#include <cstring>

#include "oe3d/core/error.h"

namespace oe3d::io::detail {

// libpng's structures, the input and the last error message. Trivially destructible members
// only: libpng longjmps out of its own frames into the setjmp frames below.
struct PngDecoder::Reader {
    png_structp png = nullptr;
    png_infop info = nullptr;
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
    std::size_t position = 0;
    char message[160] = "unknown error";
};

namespace {

// Decoded images larger than this are refused before decoding (callers check tighter bounds).
constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 25;

void OnError(png_structp png, png_const_charp message) {
    auto* reader = static_cast<PngDecoder::Reader*>(png_get_error_ptr(png));
    std::strncpy(reader->message, message != nullptr ? message : "error",
                 sizeof(reader->message) - 1);
    reader->message[sizeof(reader->message) - 1] = '\0';
    png_longjmp(png, 1);
}

void OnWarning(png_structp, png_const_charp) {}  // benign (e.g. an odd iCCP profile): ignored

void OnRead(png_structp png, png_bytep out, png_size_t length) {
    auto* reader = static_cast<PngDecoder::Reader*>(png_get_io_ptr(png));
    if (length > reader->size - reader->position) png_error(png, "file is truncated");
    std::memcpy(out, reader->data + reader->position, length);
    reader->position += length;
}

// The setjmp frames: nothing in them has a destructor.
bool ReadInfo(PngDecoder::Reader* reader) {
    if (setjmp(png_jmpbuf(reader->png))) return false;
    png_set_sig_bytes(reader->png, 8);
    png_read_info(reader->png, reader->info);
    return true;
}

bool SetTransforms(PngDecoder::Reader* reader, int colour_type, int bit_depth) {
    if (setjmp(png_jmpbuf(reader->png))) return false;
    png_structp png = reader->png;
    if (colour_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (colour_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    // A palette's transparency (tRNS) becomes alpha as the palette expands: dropped like alpha.
    if ((colour_type & PNG_COLOR_MASK_ALPHA) != 0 || colour_type == PNG_COLOR_TYPE_PALETTE) {
        png_set_strip_alpha(png);
    }
    png_set_interlace_handling(png);
    png_read_update_info(png, reader->info);
    return true;
}

bool ReadRows(PngDecoder::Reader* reader, png_bytepp rows) {
    if (setjmp(png_jmpbuf(reader->png))) return false;
    png_read_image(reader->png, rows);
    return true;  // the chunks after the image data (text, time) are not read
}

// ---- The direct path: libdeflate inflates the image data in one call, the rows are unfiltered
// here (PNG specification, 3rd edition, section 7.3 and 9). It takes only what it can decode
// exactly as libpng would; anything it does not take, or any doubt about the data, and
// Decode() goes on with libpng from where libpng stopped (so errors and libpng's leniencies
// stay libpng's).

std::uint32_t BigEndian32(const std::uint8_t* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           std::uint32_t{p[3]};
}

// Bytes after the image data and after the zero row, for LoadPixel's 8-byte loads.
constexpr std::size_t kPadding = 8;

// The layouts the direct path decodes: not interlaced, 8 or 16 bits per sample, grey, grey +
// alpha, RGB or RGBA (palettes, fewer bits and Adam7 go to libpng).
bool DirectLayout(const PngHeader& header) {
    return !header.interlaced && (header.bit_depth == 8 || header.bit_depth == 16) &&
           (header.colour_type == PNG_COLOR_TYPE_GRAY ||
            header.colour_type == PNG_COLOR_TYPE_GRAY_ALPHA ||
            header.colour_type == PNG_COLOR_TYPE_RGB ||
            header.colour_type == PNG_COLOR_TYPE_RGB_ALPHA);
}

// One pixel's kB bytes (kB <= 8) as 16-bit lanes, and back (lanes of 0..255). The load
// reads 8 bytes (the rows are padded); the store writes kB: a wider store would overlap the
// next load and stall it.
template <int kB>
__m128i LoadPixel(const std::uint8_t* p) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, p, 8);
    if constexpr (kB < 8) bits &= (std::uint64_t{1} << (8 * kB)) - 1;
    return _mm_unpacklo_epi8(_mm_cvtsi64_si128(static_cast<long long>(bits)), _mm_setzero_si128());
}
template <int kB>
void StorePixel(std::uint8_t* p, __m128i lanes) {
    const auto bits =
        static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_packus_epi16(lanes, _mm_setzero_si128())));
    if constexpr (kB == 3) {
        const auto low = static_cast<std::uint16_t>(bits);
        std::memcpy(p, &low, 2);
        p[2] = static_cast<std::uint8_t>(bits >> 16);
    } else if constexpr (kB == 6) {
        const auto low = static_cast<std::uint32_t>(bits);
        const auto high = static_cast<std::uint16_t>(bits >> 32);
        std::memcpy(p, &low, 4);
        std::memcpy(p + 4, &high, 2);
    } else {
        std::memcpy(p, &bits, kB);
    }
}
// |x| and mask ? yes : no on 16-bit lanes: one instruction with SSSE3 / SSE4.1 (-march=native
// on this machine), else SSE2's two or three.
__m128i Abs16(__m128i x) {
#ifdef __SSSE3__
    return _mm_abs_epi16(x);
#else
    return _mm_max_epi16(x, _mm_sub_epi16(_mm_setzero_si128(), x));
#endif
}
__m128i Select(__m128i mask, __m128i yes, __m128i no) {
#ifdef __SSE4_1__
    return _mm_blendv_epi8(no, yes, mask);
#else
    return _mm_or_si128(_mm_and_si128(mask, yes), _mm_andnot_si128(mask, no));
#endif
}

// Reverses one row's filter in place (kB bytes per pixel); `prev` is the row above, already
// unfiltered (zeros above the first row). The filters work on bytes modulo 256, one pixel's
// bytes at a time in 16-bit lanes whose high bytes stay 0 (the Paeth predictor needs 9 bits
// signed), so a byte-wise add is the sum modulo 256. False for an unknown filter type.
template <int kB>
bool Unfilter(std::uint8_t filter, std::uint8_t* row, const std::uint8_t* prev,
              std::size_t pixels) {
    const std::size_t n = pixels * kB;
    switch (filter) {
        case 0:
            return true;
        case 1: {  // Sub: x + a
            __m128i a = _mm_setzero_si128();
            for (std::size_t i = 0; i < n; i += kB) {
                a = _mm_add_epi8(LoadPixel<kB>(row + i), a);
                StorePixel<kB>(row + i, a);
            }
            return true;
        }
        case 2:  // Up: x + b
            for (std::size_t i = 0; i < n; ++i)
                row[i] = static_cast<std::uint8_t>(row[i] + prev[i]);
            return true;
        case 3: {  // Average: x + floor((a + b) / 2)
            __m128i a = _mm_setzero_si128();
            for (std::size_t i = 0; i < n; i += kB) {
                const __m128i b = LoadPixel<kB>(prev + i);
                a = _mm_add_epi8(LoadPixel<kB>(row + i), _mm_srli_epi16(_mm_add_epi16(a, b), 1));
                StorePixel<kB>(row + i, a);
            }
            return true;
        }
        case 4: {  // Paeth: x + the one of a, b, c nearest p = a + b - c (ties: a, then b)
            // a if |p - a| <= min(|p - b|, |p - c|), else b if |p - b| <= |p - c|, else c:
            // |p - a| = |b - c| does not wait for the pixel on the left.
            __m128i a = _mm_setzero_si128(), c = _mm_setzero_si128();
            for (std::size_t i = 0; i < n; i += kB) {
                const __m128i b = LoadPixel<kB>(prev + i);
                const __m128i x = LoadPixel<kB>(row + i);
                const __m128i bc = _mm_sub_epi16(b, c);
                const __m128i pa = Abs16(bc);
                const __m128i ac = _mm_sub_epi16(a, c);
                const __m128i pb = Abs16(ac);
                const __m128i pc = Abs16(_mm_add_epi16(ac, bc));
                const __m128i b_or_c = Select(_mm_cmpgt_epi16(pb, pc), c, b);
                const __m128i nearest =
                    Select(_mm_cmpgt_epi16(pa, _mm_min_epi16(pb, pc)), b_or_c, a);
                a = _mm_add_epi8(x, nearest);
                StorePixel<kB>(row + i, a);
                c = b;
            }
            return true;
        }
        default:
            return false;
    }
}

// Unfilters every row of `raw` (each its filter type byte, then the row) in place, kB bytes a
// pixel. False for an unknown filter type.
template <int kB>
bool UnfilterImage(std::uint8_t* raw, std::size_t width, std::size_t height) {
    const std::size_t stride = width * kB + 1;
    const std::vector<std::uint8_t> zeros(width * kB + kPadding, 0);
    for (std::size_t y = 0; y < height; ++y) {
        std::uint8_t* row = raw + y * stride + 1;
        const std::uint8_t* prev = y == 0 ? zeros.data() : row - stride;
        if (!Unfilter<kB>(row[-1], row, prev, width)) return false;
    }
    return true;
}

struct DeflateDecompressor {
    void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// Decodes the image data into `out`, or returns false having changed nothing libpng reads (the
// reader's position is untouched) when the layout is not one it decodes or anything about the
// data is not as it should be.
bool DecodeDirect(const PngDecoder::Reader& reader, const PngHeader& header, PngPixels& out) {
    if (!DirectLayout(header)) return false;
    // png_read_info stops right after the first IDAT chunk's length and type.
    const std::uint8_t* data = reader.data;
    std::size_t at = reader.position;
    if (at < 8 || std::memcmp(data + at - 4, "IDAT", 4) != 0) return false;
    at -= 8;
    // The IDAT chunks, each checked against its CRC; the zlib stream is their data joined.
    std::vector<std::span<const std::uint8_t>> parts;
    std::size_t stream_bytes = 0;
    while (reader.size - at >= 12 && std::memcmp(data + at + 4, "IDAT", 4) == 0) {
        const std::uint32_t length = BigEndian32(data + at);
        if (length > 0x7fffffffu || length > reader.size - at - 12) return false;
        const std::uint32_t crc = BigEndian32(data + at + 8 + length);
        if (libdeflate_crc32(0, data + at + 4, std::size_t{length} + 4) != crc) return false;
        parts.emplace_back(data + at + 8, length);
        stream_bytes += length;
        at += 12 + std::size_t{length};
    }
    if (stream_bytes < 2) return false;
    const int samples = header.colour_type == PNG_COLOR_TYPE_GRAY         ? 1
                        : header.colour_type == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                        : header.colour_type == PNG_COLOR_TYPE_RGB        ? 3
                                                                          : 4;
    const int sample_bytes = header.bit_depth / 8;
    const std::size_t width = static_cast<std::size_t>(header.width);
    const std::size_t height = static_cast<std::size_t>(header.height);
    const std::size_t raw_bytes =
        (width * static_cast<std::size_t>(samples * sample_bytes) + 1) * height;
    // DEFLATE expands at most 1032:1; a shorter stream cannot hold the image (libpng reports it).
    if (raw_bytes / 1032 > stream_bytes + 64) return false;
    std::vector<std::uint8_t> joined;
    const std::uint8_t* stream = parts.front().data();
    if (parts.size() > 1) {
        joined.reserve(stream_bytes);
        for (const auto part : parts) joined.insert(joined.end(), part.begin(), part.end());
        stream = joined.data();
    }
    // A 32 KiB window (CINFO 7) only: libpng lets zlib take the window from the header, and
    // zlib refuses distances beyond a smaller one that libdeflate would accept.
    if ((stream[0] >> 4) != 7) return false;

    std::unique_ptr<libdeflate_decompressor, DeflateDecompressor> inflater(
        libdeflate_alloc_decompressor());
    if (!inflater) return false;
    auto raw = std::make_unique_for_overwrite<std::uint8_t[]>(raw_bytes + kPadding);
    std::memset(raw.get() + raw_bytes, 0, kPadding);
    std::size_t in_used = 0, out_size = 0;
    if (libdeflate_zlib_decompress_ex(inflater.get(), stream, stream_bytes, raw.get(), raw_bytes,
                                      &in_used, &out_size) != LIBDEFLATE_SUCCESS ||
        out_size != raw_bytes) {
        return false;
    }

    const std::size_t pixel_bytes = static_cast<std::size_t>(samples * sample_bytes);
    bool unfiltered = false;
    switch (pixel_bytes) {
        case 1:
            unfiltered = UnfilterImage<1>(raw.get(), width, height);
            break;
        case 2:
            unfiltered = UnfilterImage<2>(raw.get(), width, height);
            break;
        case 3:
            unfiltered = UnfilterImage<3>(raw.get(), width, height);
            break;
        case 4:
            unfiltered = UnfilterImage<4>(raw.get(), width, height);
            break;
        case 6:
            unfiltered = UnfilterImage<6>(raw.get(), width, height);
            break;
        case 8:
            unfiltered = UnfilterImage<8>(raw.get(), width, height);
            break;
        default:
            break;
    }
    if (!unfiltered) return false;
    out.channels = samples == 2 || samples == 4 ? samples - 1 : samples;
    out.bit_depth = header.bit_depth;
    out.offset = 1;
    out.stride = width * pixel_bytes + 1;
    out.pixel_bytes = pixel_bytes;
    out.data = std::move(raw);
    return true;
}

}  // namespace

bool PngHeader::Grey() const {
    return colour_type == PNG_COLOR_TYPE_GRAY || colour_type == PNG_COLOR_TYPE_GRAY_ALPHA;
}

std::string PngHeader::Describe() const {
    std::string kind;
    switch (colour_type) {
        case PNG_COLOR_TYPE_GRAY:
            kind = "grey";
            break;
        case PNG_COLOR_TYPE_GRAY_ALPHA:
            kind = "grey + alpha";
            break;
        case PNG_COLOR_TYPE_RGB:
            kind = "RGB";
            break;
        case PNG_COLOR_TYPE_RGB_ALPHA:
            kind = "RGBA";
            break;
        case PNG_COLOR_TYPE_PALETTE:
            kind = "palette";
            break;
        default:
            kind = "colour type " + std::to_string(colour_type);
    }
    return std::to_string(bit_depth) + "-bit " + kind;
}

PngDecoder::PngDecoder(std::span<const std::uint8_t> bytes, std::string name)
    : name_(std::move(name)) {
    if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) {
        throw FormatError(name_ + ": not a PNG file");
    }
    reader_.reset(new Reader);
    reader_->data = bytes.data();
    reader_->size = bytes.size();
    reader_->position = 8;
    reader_->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, reader_.get(), OnError, OnWarning);
    if (reader_->png != nullptr) reader_->info = png_create_info_struct(reader_->png);
    if (reader_->png == nullptr || reader_->info == nullptr) {
        std::strcpy(reader_->message, "out of memory");
        Fail();
    }
    png_set_read_fn(reader_->png, reader_.get(), OnRead);
    png_set_user_limits(reader_->png, 1u << 16, 1u << 16);
    if (!ReadInfo(reader_.get())) Fail();
    png_uint_32 width = 0, height = 0;
    int bit_depth = 0, colour_type = 0, interlace = 0;
    png_get_IHDR(reader_->png, reader_->info, &width, &height, &bit_depth, &colour_type, &interlace,
                 nullptr, nullptr);
    header_.width = static_cast<int>(width);
    header_.height = static_cast<int>(height);
    header_.bit_depth = bit_depth;
    header_.colour_type = colour_type;
    header_.interlaced = interlace != PNG_INTERLACE_NONE;
}

void PngDecoder::ReaderDeleter::operator()(Reader* reader) const {
    if (reader->png != nullptr) {
        png_destroy_read_struct(&reader->png, reader->info != nullptr ? &reader->info : nullptr,
                                nullptr);
    }
    delete reader;
}

void PngDecoder::Fail() const {
    std::string message = name_ + ": PNG: " + reader_->message;
    throw FormatError(message);
}

PngPixels PngDecoder::Decode() {
    if (decoded_) throw FormatError(name_ + ": PNG: decoded twice");
    decoded_ = true;
    const std::uint64_t pixels =
        static_cast<std::uint64_t>(header_.width) * static_cast<std::uint64_t>(header_.height);
    if (pixels == 0 || pixels > kMaxPixels) {
        throw FormatError(name_ + ": PNG of " + std::to_string(header_.width) + " x " +
                          std::to_string(header_.height) + " pixels is too large");
    }
    PngPixels out;
    out.width = header_.width;
    out.height = header_.height;
    if (DecodeDirect(*reader_, header_, out)) return out;
    if (!SetTransforms(reader_.get(), header_.colour_type, header_.bit_depth)) Fail();
    out.channels = static_cast<int>(png_get_channels(reader_->png, reader_->info));
    out.bit_depth = static_cast<int>(png_get_bit_depth(reader_->png, reader_->info));
    const std::size_t row_bytes = png_get_rowbytes(reader_->png, reader_->info);
    const std::size_t row_samples = static_cast<std::size_t>(out.width) * out.channels;
    if ((out.channels != 1 && out.channels != 3) || (out.bit_depth != 8 && out.bit_depth != 16) ||
        row_bytes != row_samples * static_cast<std::size_t>(out.bit_depth / 8)) {
        throw FormatError(name_ + ": PNG: unsupported layout (" + header_.Describe() + ")");
    }
    const std::size_t height = static_cast<std::size_t>(out.height);
    out.offset = 0;
    out.stride = row_bytes;
    out.pixel_bytes = static_cast<std::size_t>(out.channels * out.bit_depth / 8);
    out.data = std::make_unique<std::uint8_t[]>(row_bytes * height + kPadding);
    std::vector<png_bytep> rows(height);
    for (std::size_t y = 0; y < height; ++y) rows[y] = out.data.get() + y * row_bytes;
    if (!ReadRows(reader_.get(), rows.data())) Fail();
    return out;
}

}  // namespace oe3d::io::detail
