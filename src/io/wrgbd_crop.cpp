#include "oe3d/io/wrgbd_crop.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <limits>
#include <string_view>
#include <thread>
#include <vector>

#include "file_bytes.h"
#include "oe3d/core/error.h"
#include "png_image.h"

namespace oe3d::io {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kDepthSuffix = "_depthcrop.png";
constexpr std::size_t kMaxLocBytes = 256;

std::string Lower(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return text;
}

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view TrimBlanks(std::string_view text) {
    while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
    while (!text.empty() && IsBlank(text.back())) text.remove_suffix(1);
    return text;
}

struct Corner {
    int x = 0;
    int y = 0;
};

// "x,y" (blanks around either number allowed, a trailing newline too): the crop's corner.
Corner ParseLoc(std::span<const std::uint8_t> bytes, const std::string& name) {
    const std::string_view all(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    const auto malformed = [&]() {
        return FormatError(name + ": expected 'x,y' (the crop's top-left corner in the frame), " +
                           (all.empty() ? std::string("file is empty")
                                        : "found '" + detail::Printable(TrimBlanks(all)) + "'"));
    };
    if (bytes.size() > kMaxLocBytes) throw malformed();
    std::string_view text = TrimBlanks(all);
    if (text.starts_with("\xEF\xBB\xBF")) text = TrimBlanks(text.substr(3));  // a UTF-8 BOM
    const std::size_t comma = text.find(',');
    if (comma == std::string_view::npos) throw malformed();
    const std::string_view xs = TrimBlanks(text.substr(0, comma));
    const std::string_view ys = TrimBlanks(text.substr(comma + 1));
    const auto digits = [](std::string_view s) {
        return !s.empty() && s.size() <= 9 &&
               std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
    };
    if (!digits(xs) || !digits(ys)) throw malformed();
    const auto x = detail::ParseUnsigned(xs);
    const auto y = detail::ParseUnsigned(ys);
    if (!x || !y) throw malformed();
    return {static_cast<int>(*x), static_cast<int>(*y)};
}

std::string Size(int width, int height) {
    return std::to_string(width) + " x " + std::to_string(height);
}

// The decoder of a companion PNG (colour or mask), checked to have the depth crop's size.
void CheckSameSize(const detail::PngHeader& header, const detail::PngHeader& depth,
                   const std::string& name, const char* what) {
    if (header.width != depth.width || header.height != depth.height) {
        throw FormatError(name + ": " + what + " of " + Size(header.width, header.height) +
                          " pixels, the depth crop has " + Size(depth.width, depth.height));
    }
}

// Median of `values` (the lower one of an even count); reorders them.
float LowerMedian(std::vector<float>& values) {
    const auto middle = values.begin() + static_cast<std::ptrdiff_t>((values.size() - 1) / 2);
    std::nth_element(values.begin(), middle, values.end());
    return *middle;
}

}  // namespace

void WrgbdCropParams::Validate() const {
    const auto positive = [](float v) { return std::isfinite(v) && v > 0.0f; };
    if (!positive(fx)) throw InvalidArgument("wrgbd crop: fx must be finite and > 0");
    if (!positive(fy)) throw InvalidArgument("wrgbd crop: fy must be finite and > 0");
    if (!std::isfinite(cx)) throw InvalidArgument("wrgbd crop: cx must be finite");
    if (!std::isfinite(cy)) throw InvalidArgument("wrgbd crop: cy must be finite");
    if (frame_width < 1 || frame_width > 65535) {
        throw InvalidArgument("wrgbd crop: frame_width must be in 1..65535");
    }
    if (frame_height < 1 || frame_height > 65535) {
        throw InvalidArgument("wrgbd crop: frame_height must be in 1..65535");
    }
    if (!positive(depth_units_per_metre)) {
        throw InvalidArgument("wrgbd crop: depth_units_per_metre must be finite and > 0");
    }
    if (!std::isfinite(depth_band) || depth_band < 0.0f) {
        throw InvalidArgument("wrgbd crop: depth_band must be finite and >= 0 (0 = off)");
    }
    if (decode_threads != 1 && decode_threads != 2) {
        throw InvalidArgument("wrgbd crop: decode_threads must be 1 or 2");
    }
}

bool IsWrgbdDepthCrop(const fs::path& path) {
    const std::string name = Lower(path.filename().string());
    return name.size() > kDepthSuffix.size() && name.ends_with(kDepthSuffix);
}

WrgbdCropFiles WrgbdCropFilesOf(const fs::path& depth) {
    if (!IsWrgbdDepthCrop(depth)) {
        throw InvalidInput(depth.string() + ": not a Washington RGB-D depth crop (<view>" +
                           std::string(kDepthSuffix) + ")");
    }
    const std::string name = depth.filename().string();
    const std::string stem = name.substr(0, name.size() - kDepthSuffix.size());
    const fs::path folder = depth.parent_path();
    return {depth, folder / (stem + "_crop.png"), folder / (stem + "_maskcrop.png"),
            folder / (stem + "_loc.txt")};
}

std::vector<fs::path> WrgbdCropInputs(const fs::path& depth, const WrgbdCropParams& params) {
    const WrgbdCropFiles files = WrgbdCropFilesOf(depth);
    std::vector<fs::path> inputs{files.depth, files.colour, files.loc};
    std::error_code error;
    if (params.use_mask && fs::exists(files.mask, error)) inputs.push_back(files.mask);
    return inputs;
}

PointCloud LoadWrgbdCrop(const fs::path& depth, const WrgbdCropParams& params) {
    params.Validate();
    const WrgbdCropFiles files = WrgbdCropFilesOf(depth);
    const auto depth_bytes = detail::ReadFileBytes(files.depth);
    const auto colour_bytes = detail::ReadFileBytes(files.colour);
    const auto loc_bytes = detail::ReadFileBytes(files.loc);
    std::vector<std::uint8_t> mask_bytes;
    std::error_code error;
    const bool mask = params.use_mask && fs::exists(files.mask, error);
    if (mask) mask_bytes = detail::ReadFileBytes(files.mask);
    WrgbdCropBytes bytes{depth_bytes, colour_bytes, loc_bytes, std::nullopt, files};
    if (mask) bytes.mask = std::span<const std::uint8_t>(mask_bytes);
    return ParseWrgbdCrop(bytes, params);
}

PointCloud ParseWrgbdCrop(const WrgbdCropBytes& bytes, const WrgbdCropParams& params) {
    params.Validate();
    const WrgbdCropFiles& names = bytes.names;
    const std::string depth_name = names.depth.string();
    const Corner corner = ParseLoc(bytes.loc, names.loc.string());

    detail::PngDecoder depth_png(bytes.depth, depth_name);
    const detail::PngHeader& depth = depth_png.header();
    if (depth.bit_depth != 16 || depth.colour_type != 0 /* PNG_COLOR_TYPE_GRAY */) {
        throw FormatError(depth_name + ": a depth crop must be a 16-bit grey PNG, this one is " +
                          depth.Describe());
    }
    // A crop may run past the frame's right or bottom edge (the distribution has such views,
    // and back-projection needs only the pixel coordinates); its corner must lie in the frame
    // and it can be no larger than the frame.
    if (corner.x >= params.frame_width || corner.y >= params.frame_height) {
        throw FormatError(names.loc.string() + ": the crop's corner (" + std::to_string(corner.x) +
                          ", " + std::to_string(corner.y) + ") is outside the " +
                          Size(params.frame_width, params.frame_height) + " frame");
    }
    if (depth.width > params.frame_width || depth.height > params.frame_height) {
        throw FormatError(depth_name + ": a crop of " + Size(depth.width, depth.height) +
                          " pixels is larger than the " +
                          Size(params.frame_width, params.frame_height) + " frame");
    }
    detail::PngDecoder colour_png(bytes.colour, names.colour.string());
    CheckSameSize(colour_png.header(), depth, names.colour.string(), "colour crop");
    std::optional<detail::PngDecoder> mask_png;
    if (bytes.mask) {
        mask_png.emplace(*bytes.mask, names.mask.string());
        CheckSameSize(mask_png->header(), depth, names.mask.string(), "mask");
    }

    detail::PngPixels d, c, m;
    if (params.decode_threads == 2) {
        // The decoders share nothing (png_image.h). Errors are reported in the sequential
        // order: the depth crop's first.
        std::exception_ptr companion_error;
        std::thread companion([&]() {
            try {
                c = colour_png.Decode();
                if (mask_png) m = mask_png->Decode();
            } catch (...) {
                companion_error = std::current_exception();
            }
        });
        std::exception_ptr depth_error;
        try {
            d = depth_png.Decode();
        } catch (...) {
            depth_error = std::current_exception();
        }
        companion.join();
        if (depth_error) std::rethrow_exception(depth_error);
        if (companion_error) std::rethrow_exception(companion_error);
    } else {
        d = depth_png.Decode();
        c = colour_png.Decode();
        if (mask_png) m = mask_png->Decode();
    }

    // The pixels kept: a valid depth, inside the mask (one flag per crop pixel).
    const int width = d.width;
    const int height = d.height;
    const std::size_t w = static_cast<std::size_t>(width);
    const std::size_t pixels = w * static_cast<std::size_t>(height);
    // The depth crop's samples in host order, row-major.
    std::vector<std::uint16_t> depths(pixels);
    for (int v = 0; v < height; ++v) {
        const std::uint8_t* from = d.Row(v);
        std::uint16_t* to = depths.data() + static_cast<std::size_t>(v) * w;
        for (std::size_t u = 0; u < w; ++u) {
            to[u] = static_cast<std::uint16_t>((from[2 * u] << 8) | from[2 * u + 1]);
        }
    }
    std::vector<std::uint8_t> keep(pixels);
    std::size_t valid = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
        keep[p] = depths[p] != 0 ? 1 : 0;
        valid += keep[p];
    }
    if (valid == 0) {
        throw FormatError(depth_name + ": no valid depth pixel (every depth is 0)");
    }
    std::size_t n = valid;
    if (mask_png) {
        // Inside: any byte of the pixel's grey or colour samples is non-zero (alpha aside).
        const std::size_t sample_bytes = static_cast<std::size_t>(m.channels * m.bit_depth / 8);
        n = 0;
        for (int v = 0; v < height; ++v) {
            const std::uint8_t* from = m.Row(v);
            std::uint8_t* flags = keep.data() + static_cast<std::size_t>(v) * w;
            for (std::size_t u = 0; u < w; ++u) {
                const std::uint8_t* pixel = from + u * m.pixel_bytes;
                bool inside = false;
                for (std::size_t k = 0; k < sample_bytes; ++k) inside = inside || pixel[k] != 0;
                flags[u] = flags[u] != 0 && inside ? 1 : 0;
                n += flags[u];
            }
        }
    }
    if (n == 0) {
        throw FormatError(names.mask.string() + ": no pixel with a valid depth inside the mask");
    }

    const float units = params.depth_units_per_metre;
    if (params.depth_band > 0.0f) {
        std::vector<float> central;
        for (int v = 0; v < height; ++v) {
            if (4 * v < height || 4 * v >= 3 * height) continue;
            for (int u = 0; u < width; ++u) {
                const std::size_t p = static_cast<std::size_t>(v) * w + static_cast<std::size_t>(u);
                if (keep[p] != 0 && 4 * u >= width && 4 * u < 3 * width) {
                    central.push_back(static_cast<float>(depths[p]));
                }
            }
        }
        if (central.empty()) {
            for (std::size_t p = 0; p < pixels; ++p) {
                if (keep[p] != 0) central.push_back(static_cast<float>(depths[p]));
            }
        }
        const float centre = LowerMedian(central) / units;
        n = 0;
        for (std::size_t p = 0; p < pixels; ++p) {
            const float z = static_cast<float>(depths[p]) / units;
            if (keep[p] != 0 && std::abs(z - centre) > params.depth_band) keep[p] = 0;
            n += keep[p];
        }
    }

    // X = (U - cx) Z / fx as ((U - cx) / fx) Z, the factors once per column and row; Z for a
    // whole row at a time (vectorised: the same correctly rounded division for every pixel).
    std::vector<float> column(w), row(static_cast<std::size_t>(height)), z_row(w);
    for (int u = 0; u < width; ++u) {
        column[static_cast<std::size_t>(u)] =
            (static_cast<float>(corner.x + u) - params.cx) / params.fx;
    }
    for (int v = 0; v < height; ++v) {
        row[static_cast<std::size_t>(v)] =
            (static_cast<float>(corner.y + v) - params.cy) / params.fy;
    }
    PointCloud cloud;
    cloud.points.resize(n);
    cloud.colours.resize(n);
    cloud.image_coords.resize(n);
    const bool organized = height > 1;
    if (organized) cloud.pixel.resize(n);
    // Colour: the first byte of each sample (a 16-bit one's high byte); grey crops: grey points.
    const std::size_t sample_bytes = static_cast<std::size_t>(c.bit_depth / 8);
    const std::size_t green = c.channels == 3 ? sample_bytes : 0;
    const std::size_t blue = c.channels == 3 ? 2 * sample_bytes : 0;
    const bool pcd_frame = params.frame == CropFrame::kWrgbdPcd;
    // Raw pointers: stores through the colours' bytes could alias a vector's own pointers and
    // would make the compiler reload them for every point.
    Eigen::Vector3f* points = cloud.points.data();
    std::array<std::uint8_t, 3>* point_colours = cloud.colours.data();
    Eigen::Vector2i* coords = cloud.image_coords.data();
    std::int32_t* pixel_of = organized ? cloud.pixel.data() : nullptr;
    const std::uint8_t* flags = keep.data();
    const float* z_of = z_row.data();
    const float* x_factor = column.data();
    const std::size_t colour_pixel_bytes = c.pixel_bytes;
    std::size_t j = 0;
    for (int v = 0; v < height; ++v) {
        const std::size_t first = static_cast<std::size_t>(v) * w;
        for (std::size_t u = 0; u < w; ++u) {
            z_row[u] = static_cast<float>(depths[first + u]) / units;
        }
        const float row_factor = row[static_cast<std::size_t>(v)];
        const std::uint8_t* colours = c.Row(v);
        for (std::size_t u = 0; u < w; ++u) {
            if (flags[first + u] == 0) continue;
            const float z = z_of[u];
            const float x = x_factor[u] * z;
            const float y = row_factor * z;
            points[j] = pcd_frame ? Eigen::Vector3f(x, z, -y) : Eigen::Vector3f(x, y, z);
            const std::uint8_t* rgb = colours + u * colour_pixel_bytes;
            point_colours[j] = {rgb[0], rgb[green], rgb[blue]};
            coords[j] = Eigen::Vector2i(corner.x + static_cast<int>(u), corner.y + v);
            if (pixel_of != nullptr) pixel_of[j] = static_cast<std::int32_t>(first + u);
            ++j;
        }
    }
    if (organized) {
        cloud.width = width;
        cloud.height = height;
    } else {
        cloud.width = static_cast<int>(n);
        cloud.height = 1;
    }
    return cloud;
}

}  // namespace oe3d::io
