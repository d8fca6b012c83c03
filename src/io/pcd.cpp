#include "oe3d/io/pcd.h"

#include <liblzf/lzf.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <optional>
#include <string_view>

#include "file_bytes.h"
#include "oe3d/core/error.h"

namespace oe3d::io {
namespace {

static_assert(std::endian::native == std::endian::little,
              "PCD binary data is read as little-endian host order");

// Limits that keep a lying header from making the reader allocate or loop without end. Real
// files are far inside them; the data block size is always checked against the bytes present.
constexpr std::size_t kMaxHeaderBytes = 1 << 20;
constexpr std::uint64_t kMaxPoints = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint64_t kMaxCount = 1 << 20;
constexpr std::size_t kMaxPointBytes = 1 << 24;
// LZF encodes at most 264 bytes with a 3-byte back reference, so no valid stream expands by
// more than that ratio; a header claiming more is lying.
constexpr std::uint64_t kMaxLzfRatio = 100;

enum class DataKind { kAscii, kBinary, kBinaryCompressed };

struct Field {
    std::string name;
    char type = 'F';
    int size = 4;
    std::uint32_t count = 1;
    std::size_t offset = 0;  // bytes from the start of a point record (binary layout)
    std::size_t token = 0;   // index of its first value on an ascii line
    bool padding() const { return name == "_"; }
    std::size_t bytes() const { return static_cast<std::size_t>(size) * count; }
};

struct Header {
    std::vector<Field> fields;
    bool has_size = false, has_type = false;
    std::optional<std::uint64_t> width, height, points;
    Eigen::Vector3f origin = Eigen::Vector3f::Zero();
    Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
    DataKind data = DataKind::kAscii;
    std::size_t data_offset = 0;
    std::size_t point_bytes = 0;   // one record in DATA binary
    std::size_t ascii_values = 0;  // values on one DATA ascii line
};

class Reader {
  public:
    Reader(std::span<const std::uint8_t> bytes, const std::string& name)
        : bytes_(bytes), name_(name) {}

    PointCloud Read();

  private:
    [[noreturn]] void Fail(const std::string& problem) const {
        throw FormatError(name_ + ": " + problem);
    }
    void ParseHeader();
    void ParseHeaderLine(const std::vector<std::string_view>& tokens);
    void CheckHeader();
    void ReadAscii(PointCloud& cloud);
    void ReadBinary(PointCloud& cloud);
    void ReadCompressed(PointCloud& cloud);
    // `base[f]` points at field f of point 0 and consecutive points are `stride[f]` apart.
    void ReadRecords(PointCloud& cloud, const std::vector<const std::uint8_t*>& base,
                     const std::vector<std::size_t>& stride);
    std::uint64_t ParseCount(std::string_view key, std::string_view token) const;

    std::span<const std::uint8_t> bytes_;
    const std::string& name_;
    Header header_;
    std::uint64_t n_ = 0;  // POINTS
    // Index into header_.fields of each field we keep, or -1.
    int x_ = -1, y_ = -1, z_ = -1, rgb_ = -1, nx_ = -1, ny_ = -1, nz_ = -1, label_ = -1, imx_ = -1,
        imy_ = -1;
};

std::uint64_t Reader::ParseCount(std::string_view key, std::string_view token) const {
    const auto value = detail::ParseUnsigned(token);
    if (!value) {
        Fail("header " + std::string(key) + " '" + detail::Printable(token) +
             "' is not a non-negative integer");
    }
    if (*value > kMaxPoints)
        Fail("header " + std::string(key) + " " + std::string(token) +
             " is larger than a PCD file can hold");
    return *value;
}

void Reader::ParseHeaderLine(const std::vector<std::string_view>& tokens) {
    const std::string_view key = tokens[0];
    const std::size_t values = tokens.size() - 1;
    auto expect_values = [&](std::size_t n) {
        if (values != n) {
            Fail("header " + std::string(key) + " has " + std::to_string(values) +
                 " values, expected " + std::to_string(n));
        }
    };
    auto expect_per_field = [&]() {
        if (header_.fields.empty()) Fail("header " + std::string(key) + " comes before FIELDS");
        if (values != header_.fields.size()) {
            Fail("header " + std::string(key) + " has " + std::to_string(values) + " values for " +
                 std::to_string(header_.fields.size()) + " FIELDS");
        }
    };
    if (key == "VERSION") return;
    if (key == "FIELDS" || key == "COLUMNS") {
        if (!header_.fields.empty()) Fail("header FIELDS given twice");
        if (values == 0) Fail("header FIELDS is empty");
        for (std::size_t i = 1; i < tokens.size(); ++i) {
            header_.fields.push_back(Field{.name = std::string(tokens[i])});
        }
    } else if (key == "SIZE") {
        expect_per_field();
        for (std::size_t i = 0; i < values; ++i) {
            const auto size = detail::ParseUnsigned(tokens[i + 1]);
            if (!size || (*size != 1 && *size != 2 && *size != 4 && *size != 8)) {
                Fail("header SIZE '" + detail::Printable(tokens[i + 1]) + "' is not 1, 2, 4 or 8");
            }
            header_.fields[i].size = static_cast<int>(*size);
        }
        header_.has_size = true;
    } else if (key == "TYPE") {
        expect_per_field();
        for (std::size_t i = 0; i < values; ++i) {
            const std::string_view type = tokens[i + 1];
            if (type != "F" && type != "I" && type != "U") {
                Fail("header TYPE '" + detail::Printable(type) + "' is not F, I or U");
            }
            header_.fields[i].type = type[0];
        }
        header_.has_type = true;
    } else if (key == "COUNT") {
        expect_per_field();
        for (std::size_t i = 0; i < values; ++i) {
            const auto count = detail::ParseUnsigned(tokens[i + 1]);
            if (!count || *count == 0 || *count > kMaxCount) {
                Fail("header COUNT '" + detail::Printable(tokens[i + 1]) +
                     "' is not a positive field count");
            }
            header_.fields[i].count = static_cast<std::uint32_t>(*count);
        }
    } else if (key == "WIDTH") {
        expect_values(1);
        header_.width = ParseCount(key, tokens[1]);
    } else if (key == "HEIGHT") {
        expect_values(1);
        header_.height = ParseCount(key, tokens[1]);
    } else if (key == "POINTS") {
        expect_values(1);
        header_.points = ParseCount(key, tokens[1]);
    } else if (key == "VIEWPOINT") {
        expect_values(7);
        float v[7];
        for (int i = 0; i < 7; ++i) {
            const auto value = detail::ParseFloat(tokens[static_cast<std::size_t>(i) + 1]);
            if (!value || !std::isfinite(*value)) {
                Fail("header VIEWPOINT value '" +
                     detail::Printable(tokens[static_cast<std::size_t>(i) + 1]) +
                     "' is not a finite number");
            }
            v[i] = *value;
        }
        header_.origin = Eigen::Vector3f(v[0], v[1], v[2]);
        header_.orientation = Eigen::Quaternionf(v[3], v[4], v[5], v[6]);
    } else {
        Fail("unknown header line '" + detail::Printable(key) + "'");
    }
}

void Reader::ParseHeader() {
    const std::string_view text(reinterpret_cast<const char*>(bytes_.data()), bytes_.size());
    std::size_t position = 0;
    while (true) {
        if (position >= text.size()) Fail("header has no DATA line");
        if (position > kMaxHeaderBytes) Fail("no DATA line in the first megabyte");
        std::size_t end = text.find('\n', position);
        const bool last = end == std::string_view::npos;
        if (last) end = text.size();
        const auto tokens = detail::SplitBlanks(text.substr(position, end - position));
        position = last ? text.size() : end + 1;
        if (tokens.empty() || tokens[0].front() == '#') continue;
        if (tokens[0] == "DATA") {
            if (tokens.size() != 2) Fail("header DATA needs exactly one kind");
            if (tokens[1] == "ascii") {
                header_.data = DataKind::kAscii;
            } else if (tokens[1] == "binary") {
                header_.data = DataKind::kBinary;
            } else if (tokens[1] == "binary_compressed") {
                header_.data = DataKind::kBinaryCompressed;
            } else {
                Fail("unknown DATA kind '" + detail::Printable(tokens[1]) +
                     "' (expected ascii, binary or binary_compressed)");
            }
            header_.data_offset = position;
            return;
        }
        ParseHeaderLine(tokens);
    }
}

void Reader::CheckHeader() {
    if (header_.fields.empty()) Fail("header has no FIELDS");
    if (!header_.has_size) Fail("header has no SIZE");
    if (!header_.has_type) Fail("header has no TYPE");
    std::size_t offset = 0, token = 0;
    for (std::size_t i = 0; i < header_.fields.size(); ++i) {
        Field& field = header_.fields[i];
        if (field.type == 'F' && field.size != 4 && field.size != 8) {
            Fail("field " + detail::Printable(field.name) + " has TYPE F with SIZE " +
                 std::to_string(field.size) + " (only 4 or 8)");
        }
        field.offset = offset;
        field.token = token;
        offset += field.bytes();
        token += field.count;
        if (offset > kMaxPointBytes) Fail("a point record is larger than 16 MB");
        const int index = static_cast<int>(i);
        auto claim = [&](int& slot) {
            if (slot < 0) slot = index;
        };
        const std::string& name = field.name;
        if (name == "x") claim(x_);
        if (name == "y") claim(y_);
        if (name == "z") claim(z_);
        if ((name == "rgb" || name == "rgba") && field.size == 4) claim(rgb_);
        if (name == "normal_x") claim(nx_);
        if (name == "normal_y") claim(ny_);
        if (name == "normal_z") claim(nz_);
        if (name == "label") claim(label_);
        if (name == "imX") claim(imx_);
        if (name == "imY") claim(imy_);
    }
    header_.point_bytes = offset;
    header_.ascii_values = token;
    if (x_ < 0 || y_ < 0 || z_ < 0) Fail("FIELDS lack x, y or z");
    if (nx_ < 0 || ny_ < 0 || nz_ < 0) nx_ = ny_ = nz_ = -1;
    if (imx_ < 0 || imy_ < 0) imx_ = imy_ = -1;

    if (!header_.width && !header_.points) Fail("header has neither WIDTH nor POINTS");
    const std::uint64_t height = header_.height.value_or(1);
    if (height == 0) Fail("header HEIGHT is 0");
    const std::uint64_t width = header_.width.value_or(*header_.points / height);
    const std::uint64_t grid = width * height;  // both <= 2^32 - 1: no overflow in 64 bits
    if (grid > kMaxPoints) Fail("WIDTH x HEIGHT is larger than a PCD file can hold");
    const std::uint64_t points = header_.points.value_or(grid);
    if (points != grid) {
        Fail("POINTS " + std::to_string(points) + " != WIDTH " + std::to_string(width) +
             " x HEIGHT " + std::to_string(height));
    }
    n_ = points;
}

template <typename T>
T Load(const std::uint8_t* p) {
    T value;
    std::memcpy(&value, p, sizeof(T));
    return value;
}

// The value of one element of a field as a double (exact for every type but 64-bit integers
// beyond 2^53, which no field we keep uses).
double ValueAt(const std::uint8_t* p, char type, int size) {
    switch (type) {
        case 'F':
            return size == 4 ? static_cast<double>(Load<float>(p)) : Load<double>(p);
        case 'U':
            switch (size) {
                case 1:
                    return Load<std::uint8_t>(p);
                case 2:
                    return Load<std::uint16_t>(p);
                case 4:
                    return Load<std::uint32_t>(p);
                default:
                    return static_cast<double>(Load<std::uint64_t>(p));
            }
        default:
            switch (size) {
                case 1:
                    return Load<std::int8_t>(p);
                case 2:
                    return Load<std::int16_t>(p);
                case 4:
                    return Load<std::int32_t>(p);
                default:
                    return static_cast<double>(Load<std::int64_t>(p));
            }
    }
}

std::uint32_t ToUint32(double value) {
    if (!(value >= 0.0)) return 0;
    if (value >= 4294967295.0) return std::numeric_limits<std::uint32_t>::max();
    return static_cast<std::uint32_t>(value);
}

int ToInt(double value) {
    if (!std::isfinite(value)) return 0;
    const double clamped = std::clamp(value, -2147483648.0, 2147483647.0);
    return static_cast<int>(std::lround(clamped));
}

std::array<std::uint8_t, 3> UnpackRgb(std::uint32_t packed) {
    return {static_cast<std::uint8_t>((packed >> 16) & 0xff),
            static_cast<std::uint8_t>((packed >> 8) & 0xff),
            static_cast<std::uint8_t>(packed & 0xff)};
}

void Reader::ReadRecords(PointCloud& cloud, const std::vector<const std::uint8_t*>& base,
                         const std::vector<std::size_t>& stride) {
    const auto& fields = header_.fields;
    auto at = [&](int f, std::uint64_t i) {
        return base[static_cast<std::size_t>(f)] + i * stride[static_cast<std::size_t>(f)];
    };
    auto value = [&](int f, std::uint64_t i) {
        const Field& field = fields[static_cast<std::size_t>(f)];
        return ValueAt(at(f, i), field.type, field.size);
    };
    // n_ was checked against the bytes present, so reserving it is bounded by the file size.
    const auto n = static_cast<std::size_t>(n_);
    cloud.points.reserve(n);
    if (rgb_ >= 0) cloud.colours.reserve(n);
    if (nx_ >= 0) cloud.normals.reserve(n);
    if (label_ >= 0) cloud.labels.reserve(n);
    if (imx_ >= 0) cloud.image_coords.reserve(n);
    if (cloud.organized()) cloud.pixel.reserve(n);
    for (std::uint64_t i = 0; i < n_; ++i) {
        const Eigen::Vector3f p(static_cast<float>(value(x_, i)), static_cast<float>(value(y_, i)),
                                static_cast<float>(value(z_, i)));
        if (!p.allFinite()) continue;
        cloud.points.push_back(p);
        if (rgb_ >= 0) cloud.colours.push_back(UnpackRgb(Load<std::uint32_t>(at(rgb_, i))));
        if (nx_ >= 0) {
            cloud.normals.emplace_back(static_cast<float>(value(nx_, i)),
                                       static_cast<float>(value(ny_, i)),
                                       static_cast<float>(value(nz_, i)));
        }
        if (label_ >= 0) cloud.labels.push_back(ToUint32(value(label_, i)));
        if (imx_ >= 0)
            cloud.image_coords.emplace_back(ToInt(value(imx_, i)), ToInt(value(imy_, i)));
        if (cloud.organized()) cloud.pixel.push_back(static_cast<std::int32_t>(i));
    }
}

void Reader::ReadBinary(PointCloud& cloud) {
    const std::size_t available = bytes_.size() - header_.data_offset;
    if (header_.point_bytes != 0 && n_ > available / header_.point_bytes) {
        Fail("DATA binary: expected " + std::to_string(n_ * header_.point_bytes) +
             " bytes, file has " + std::to_string(available));
    }
    std::vector<const std::uint8_t*> base;
    std::vector<std::size_t> stride;
    for (const Field& field : header_.fields) {
        base.push_back(bytes_.data() + header_.data_offset + field.offset);
        stride.push_back(header_.point_bytes);
    }
    ReadRecords(cloud, base, stride);
}

void Reader::ReadCompressed(PointCloud& cloud) {
    const std::size_t available = bytes_.size() - header_.data_offset;
    if (available < 8) Fail("DATA binary_compressed: missing the two size words");
    const std::uint8_t* data = bytes_.data() + header_.data_offset;
    const std::uint64_t compressed = Load<std::uint32_t>(data);
    const std::uint64_t uncompressed = Load<std::uint32_t>(data + 4);
    std::size_t packed_bytes = 0;  // padding fields "_" are not stored compressed
    for (const Field& field : header_.fields) {
        if (!field.padding()) packed_bytes += field.bytes();
    }
    if (compressed > available - 8) {
        Fail("DATA binary_compressed: compressed size " + std::to_string(compressed) +
             " but only " + std::to_string(available - 8) + " bytes follow");
    }
    const std::uint64_t expected = n_ * packed_bytes;  // < 2^32 * 2^24: fits in 64 bits
    if (uncompressed != expected) {
        Fail("DATA binary_compressed: uncompressed size " + std::to_string(uncompressed) +
             " but the header's POINTS and FIELDS need " + std::to_string(expected));
    }
    if (uncompressed > compressed * kMaxLzfRatio + 64) {
        Fail("DATA binary_compressed: " + std::to_string(compressed) +
             " compressed bytes cannot hold " + std::to_string(uncompressed));
    }
    std::vector<std::uint8_t> buffer(static_cast<std::size_t>(uncompressed));
    if (uncompressed > 0) {
        const unsigned int got =
            lzf_decompress(data + 8, static_cast<unsigned int>(compressed), buffer.data(),
                           static_cast<unsigned int>(uncompressed));
        if (got != uncompressed) {
            Fail("DATA binary_compressed: LZF data decompresses to " + std::to_string(got) +
                 " bytes, not " + std::to_string(uncompressed));
        }
    }
    // Field-major layout: every point's first field, then every point's second field, ...
    std::vector<const std::uint8_t*> base;
    std::vector<std::size_t> stride;
    std::size_t offset = 0;
    for (const Field& field : header_.fields) {
        base.push_back(buffer.data() + offset);
        stride.push_back(field.padding() ? 0 : field.bytes());
        if (!field.padding()) offset += field.bytes() * static_cast<std::size_t>(n_);
    }
    ReadRecords(cloud, base, stride);
}

// One value of an ascii line as the bytes the binary layout would hold, so that the ascii path
// shares ReadRecords. rgb written as a float ("4.51e-39") keeps its bit pattern.
bool EncodeAscii(std::string_view token, const Field& field, std::uint8_t* out) {
    if (field.type == 'F') {
        if (field.size == 4) {
            const auto value = detail::ParseFloat(token);
            if (!value) return false;
            std::memcpy(out, &*value, 4);
        } else {
            const auto value = detail::ParseDouble(token);
            if (!value) return false;
            std::memcpy(out, &*value, 8);
        }
        return true;
    }
    // Integers: exact for integer text, else a number truncated toward zero.
    std::optional<std::int64_t> number = detail::ParseSigned(token);
    if (!number) {
        if (const auto unsigned_number = detail::ParseUnsigned(token)) {
            number = static_cast<std::int64_t>(*unsigned_number);
        } else if (const auto real = detail::ParseDouble(token);
                   real && std::isfinite(*real) && std::fabs(*real) < 9.2e18) {
            number = static_cast<std::int64_t>(*real);
        } else {
            return false;
        }
    }
    const std::int64_t v = *number;
    switch (field.size) {
        case 1:
            out[0] = static_cast<std::uint8_t>(v);
            break;
        case 2: {
            const auto w = static_cast<std::uint16_t>(v);
            std::memcpy(out, &w, 2);
            break;
        }
        case 4: {
            const auto w = static_cast<std::uint32_t>(v);
            std::memcpy(out, &w, 4);
            break;
        }
        default:
            std::memcpy(out, &v, 8);
    }
    return true;
}

void Reader::ReadAscii(PointCloud& cloud) {
    // The kept fields are re-encoded into a binary record per point, the rest of each line is
    // only counted.
    const std::string_view text(reinterpret_cast<const char*>(bytes_.data()) + header_.data_offset,
                                bytes_.size() - header_.data_offset);
    // A line of v values takes at least 2v - 1 bytes, so `n_` is bounded by the text present
    // before the records (at most 8 bytes per value) are allocated.
    const std::uint64_t min_line = 2 * header_.ascii_values - 1;
    if (n_ > (text.size() + 1) / min_line) {
        Fail("DATA ascii: header says " + std::to_string(n_) + " points, file has only " +
             std::to_string(text.size()) + " bytes of data");
    }
    const int kept[] = {x_, y_, z_, rgb_, nx_, ny_, nz_, label_, imx_, imy_};
    std::vector<std::uint8_t> records(static_cast<std::size_t>(n_) * header_.point_bytes);
    std::uint64_t point = 0;
    std::size_t position = 0, line_number = 0;
    while (position < text.size()) {
        std::size_t end = text.find('\n', position);
        if (end == std::string_view::npos) end = text.size();
        const auto tokens = detail::SplitBlanks(text.substr(position, end - position));
        position = end + 1;
        ++line_number;
        if (tokens.empty()) continue;
        if (point == n_) Fail("DATA ascii: more data lines than POINTS " + std::to_string(n_));
        if (tokens.size() != header_.ascii_values) {
            Fail("DATA ascii line " + std::to_string(line_number) + " has " +
                 std::to_string(tokens.size()) + " values, FIELDS need " +
                 std::to_string(header_.ascii_values));
        }
        std::uint8_t* record = records.data() + point * header_.point_bytes;
        for (const int f : kept) {
            if (f < 0) continue;
            const Field& field = header_.fields[static_cast<std::size_t>(f)];
            const std::string_view token = tokens[field.token];
            if (f == rgb_ && field.type == 'F') {
                // Some writers put the packed colour of a float rgb field as an integer
                // ("4278850590"); a packed float is never an integer other than 0.
                if (const auto packed = detail::ParseUnsigned(token);
                    packed && *packed <= std::numeric_limits<std::uint32_t>::max()) {
                    const auto bits = static_cast<std::uint32_t>(*packed);
                    std::memcpy(record + field.offset, &bits, 4);
                    continue;
                }
            }
            if (!EncodeAscii(token, field, record + field.offset)) {
                Fail("DATA ascii line " + std::to_string(line_number) + ": '" +
                     detail::Printable(token) + "' is not a valid " + field.name + " value");
            }
        }
        ++point;
    }
    if (point != n_) {
        Fail("DATA ascii: file has " + std::to_string(point) + " points, header says " +
             std::to_string(n_));
    }
    std::vector<const std::uint8_t*> base;
    std::vector<std::size_t> stride;
    for (const Field& field : header_.fields) {
        base.push_back(records.data() + field.offset);
        stride.push_back(header_.point_bytes);
    }
    ReadRecords(cloud, base, stride);
}

PointCloud Reader::Read() {
    ParseHeader();
    CheckHeader();
    PointCloud cloud;
    cloud.width = static_cast<int>(std::min<std::uint64_t>(
        header_.width.value_or(n_ / header_.height.value_or(1)), std::numeric_limits<int>::max()));
    cloud.height = static_cast<int>(
        std::min<std::uint64_t>(header_.height.value_or(1), std::numeric_limits<int>::max()));
    cloud.sensor_origin = header_.origin;
    cloud.sensor_orientation = header_.orientation;
    switch (header_.data) {
        case DataKind::kAscii:
            ReadAscii(cloud);
            break;
        case DataKind::kBinary:
            ReadBinary(cloud);
            break;
        case DataKind::kBinaryCompressed:
            ReadCompressed(cloud);
            break;
    }
    return cloud;
}

// ---------------------------------------------------------------------------------------------
// Writing.

struct Column {
    std::string name;
    char type;                                       // 'F' or 'U', all 4 bytes wide
    std::function<std::uint32_t(std::size_t)> bits;  // the 4 bytes of point i
};

void AppendFloatText(std::string& out, float value) {
    if (std::isnan(value)) {
        out += "nan";
        return;
    }
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    out.append(buffer, result.ptr);
}

}  // namespace

PointCloud ParsePcd(std::span<const std::uint8_t> bytes, const std::string& name) {
    return Reader(bytes, name).Read();
}

PointCloud LoadPcd(const std::filesystem::path& path) {
    const auto bytes = detail::ReadFileBytes(path);
    return ParsePcd(bytes, path.string());
}

void SavePcd(const std::filesystem::path& path, const PointCloud& cloud, PcdEncoding encoding) {
    const std::size_t n = cloud.size();
    auto check = [&](std::size_t size, const char* what) {
        if (size != 0 && size != n) {
            throw InvalidArgument(path.string() + ": cloud has " + std::to_string(n) +
                                  " points but " + std::to_string(size) + " " + what);
        }
    };
    check(cloud.normals.size(), "normals");
    check(cloud.colours.size(), "colours");
    check(cloud.labels.size(), "labels");
    check(cloud.image_coords.size(), "image coordinates");

    // An organized cloud whose pixels are known is written as its full grid, the dropped
    // pixels as NaN points, so that it reads back organized; `slot[g]` is the point at grid
    // cell g or n for none.
    std::uint64_t width = n, height = 1;
    std::vector<std::size_t> slot;
    if (cloud.organized() && cloud.width > 0 && cloud.pixel.size() == n) {
        width = static_cast<std::uint64_t>(cloud.width);
        height = static_cast<std::uint64_t>(cloud.height);
        slot.assign(width * height, n);
        for (std::size_t i = 0; i < n; ++i) {
            const std::int32_t g = cloud.pixel[i];
            if (g < 0 || static_cast<std::uint64_t>(g) >= width * height || slot[g] != n) {
                throw InvalidArgument(path.string() + ": pixel index " + std::to_string(g) +
                                      " is outside the grid or repeated");
            }
            slot[static_cast<std::size_t>(g)] = i;
        }
    }
    const std::size_t records = slot.empty() ? n : slot.size();
    auto point_of = [&](std::size_t r) { return slot.empty() ? r : slot[r]; };
    constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

    std::vector<Column> columns;
    for (int axis = 0; axis < 3; ++axis) {
        columns.push_back({std::string(1, "xyz"[axis]), 'F', [&, axis](std::size_t r) {
                               const std::size_t i = point_of(r);
                               return std::bit_cast<std::uint32_t>(i == n ? kNan
                                                                          : cloud.points[i][axis]);
                           }});
    }
    if (cloud.has_colour()) {
        columns.push_back({"rgb", 'F', [&](std::size_t r) {
                               const std::size_t i = point_of(r);
                               if (i == n) return std::uint32_t{0};
                               const auto& c = cloud.colours[i];
                               return (std::uint32_t{c[0]} << 16) | (std::uint32_t{c[1]} << 8) |
                                      std::uint32_t{c[2]};
                           }});
    }
    if (cloud.has_normals()) {
        for (int axis = 0; axis < 3; ++axis) {
            columns.push_back({std::string("normal_") + "xyz"[axis], 'F', [&, axis](std::size_t r) {
                                   const std::size_t i = point_of(r);
                                   return std::bit_cast<std::uint32_t>(
                                       i == n ? kNan : cloud.normals[i][axis]);
                               }});
        }
    }
    if (cloud.has_labels()) {
        columns.push_back({"label", 'U', [&](std::size_t r) {
                               const std::size_t i = point_of(r);
                               return i == n ? std::uint32_t{0} : cloud.labels[i];
                           }});
    }

    if (!cloud.image_coords.empty()) {
        for (int axis = 0; axis < 2; ++axis) {
            columns.push_back({axis == 0 ? "imX" : "imY", 'F', [&, axis](std::size_t r) {
                                   const std::size_t i = point_of(r);
                                   return std::bit_cast<std::uint32_t>(
                                       i == n ? kNan
                                              : static_cast<float>(cloud.image_coords[i][axis]));
                               }});
        }
    }

    std::string out = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
    for (const auto& column : columns) out += " " + column.name;
    out += "\nSIZE";
    for (std::size_t c = 0; c < columns.size(); ++c) out += " 4";
    out += "\nTYPE";
    for (const auto& column : columns) out += std::string(" ") + column.type;
    out += "\nCOUNT";
    for (std::size_t c = 0; c < columns.size(); ++c) out += " 1";
    out +=
        "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT";
    const auto& o = cloud.sensor_origin;
    const auto& q = cloud.sensor_orientation;
    for (const float v : {o.x(), o.y(), o.z(), q.w(), q.x(), q.y(), q.z()}) {
        out += ' ';
        AppendFloatText(out, v);
    }
    out += "\nPOINTS " + std::to_string(records) + "\nDATA ";
    switch (encoding) {
        case PcdEncoding::kAscii: {
            out += "ascii\n";
            for (std::size_t r = 0; r < records; ++r) {
                for (std::size_t c = 0; c < columns.size(); ++c) {
                    if (c > 0) out += ' ';
                    const std::uint32_t bits = columns[c].bits(r);
                    if (columns[c].type == 'U') {
                        out += std::to_string(bits);
                    } else {
                        AppendFloatText(out, std::bit_cast<float>(bits));
                    }
                }
                out += '\n';
            }
            break;
        }
        case PcdEncoding::kBinary: {
            out += "binary\n";
            out.reserve(out.size() + records * columns.size() * 4);
            for (std::size_t r = 0; r < records; ++r) {
                for (const auto& column : columns) {
                    const std::uint32_t bits = column.bits(r);
                    out.append(reinterpret_cast<const char*>(&bits), 4);
                }
            }
            break;
        }
        case PcdEncoding::kBinaryCompressed: {
            out += "binary_compressed\n";
            std::vector<std::uint8_t> raw;
            raw.reserve(records * columns.size() * 4);
            for (const auto& column : columns) {  // field-major
                for (std::size_t r = 0; r < records; ++r) {
                    const std::uint32_t bits = column.bits(r);
                    const auto* b = reinterpret_cast<const std::uint8_t*>(&bits);
                    raw.insert(raw.end(), b, b + 4);
                }
            }
            if (raw.size() > std::numeric_limits<std::uint32_t>::max() / 2) {
                throw InvalidArgument(path.string() + ": cloud too large for binary_compressed");
            }
            std::vector<std::uint8_t> packed(raw.size() + raw.size() / 16 + 64);
            std::uint32_t packed_size = 0;
            if (!raw.empty()) {
                packed_size = lzf_compress(raw.data(), static_cast<unsigned int>(raw.size()),
                                           packed.data(), static_cast<unsigned int>(packed.size()));
                if (packed_size == 0) {
                    throw IoError(path.string() + ": LZF compression failed");
                }
            }
            const auto raw_size = static_cast<std::uint32_t>(raw.size());
            out.append(reinterpret_cast<const char*>(&packed_size), 4);
            out.append(reinterpret_cast<const char*>(&raw_size), 4);
            out.append(reinterpret_cast<const char*>(packed.data()), packed_size);
            break;
        }
    }
    detail::WriteFileBytes(path, out);
}

}  // namespace oe3d::io
