#include "png_image.h"

#include <png.h>

#include <bit>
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
    if ((colour_type & PNG_COLOR_MASK_ALPHA) != 0) png_set_strip_alpha(png);
    if (bit_depth == 16 && std::endian::native == std::endian::little) png_set_swap(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, reader->info);
    return true;
}

bool ReadRows(PngDecoder::Reader* reader, png_bytepp rows) {
    if (setjmp(png_jmpbuf(reader->png))) return false;
    png_read_image(reader->png, rows);
    return true;  // the chunks after the image data (text, time) are not read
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
    if (!SetTransforms(reader_.get(), header_.colour_type, header_.bit_depth)) Fail();

    PngPixels out;
    out.width = header_.width;
    out.height = header_.height;
    out.channels = static_cast<int>(png_get_channels(reader_->png, reader_->info));
    out.bit_depth = static_cast<int>(png_get_bit_depth(reader_->png, reader_->info));
    const std::size_t row_bytes = png_get_rowbytes(reader_->png, reader_->info);
    const std::size_t row_samples = static_cast<std::size_t>(out.width) * out.channels;
    if ((out.channels != 1 && out.channels != 3) || (out.bit_depth != 8 && out.bit_depth != 16) ||
        row_bytes != row_samples * static_cast<std::size_t>(out.bit_depth / 8)) {
        throw FormatError(name_ + ": PNG: unsupported layout (" + header_.Describe() + ")");
    }
    const std::size_t height = static_cast<std::size_t>(out.height);
    out.samples.resize(row_samples * height);
    std::vector<png_bytep> rows(height);
    if (out.bit_depth == 16) {  // straight into the samples (host order, png_set_swap)
        for (std::size_t y = 0; y < height; ++y) {
            rows[y] = reinterpret_cast<png_bytep>(out.samples.data() + y * row_samples);
        }
        if (!ReadRows(reader_.get(), rows.data())) Fail();
        return out;
    }
    std::vector<std::uint8_t> bytes(row_bytes * height);
    for (std::size_t y = 0; y < height; ++y) rows[y] = bytes.data() + y * row_bytes;
    if (!ReadRows(reader_.get(), rows.data())) Fail();
    for (std::size_t i = 0; i < bytes.size(); ++i) out.samples[i] = bytes[i];
    return out;
}

}  // namespace oe3d::io::detail
