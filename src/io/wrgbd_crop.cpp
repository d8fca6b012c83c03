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
    if (static_cast<long>(corner.x) + depth.width > params.frame_width ||
        static_cast<long>(corner.y) + depth.height > params.frame_height) {
        throw FormatError(names.loc.string() + ": a crop of " + Size(depth.width, depth.height) +
                          " pixels at (" + std::to_string(corner.x) + ", " +
                          std::to_string(corner.y) + ") does not fit in the " +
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

    // The pixels kept: a valid depth, inside the mask.
    struct Kept {
        std::int32_t pixel;
        std::int32_t u, v;
    };
    const int width = d.width;
    const int height = d.height;
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    std::vector<Kept> kept;
    kept.reserve(pixels);
    std::size_t valid = 0;
    const std::size_t mch = mask_png ? static_cast<std::size_t>(m.channels) : 0;
    for (int v = 0, i = 0; v < height; ++v) {
        for (int u = 0; u < width; ++u, ++i) {
            const std::size_t p = static_cast<std::size_t>(i);
            if (d.samples[p] == 0) continue;
            ++valid;
            if (mask_png) {
                bool inside = false;
                for (std::size_t k = 0; k < mch; ++k)
                    inside = inside || m.samples[p * mch + k] != 0;
                if (!inside) continue;
            }
            kept.push_back({i, u, v});
        }
    }
    if (valid == 0) {
        throw FormatError(depth_name + ": no valid depth pixel (every depth is 0)");
    }
    if (kept.empty()) {
        throw FormatError(names.mask.string() + ": no pixel with a valid depth inside the mask");
    }

    const float units = params.depth_units_per_metre;
    const auto depth_of = [&](const Kept& k) {
        return static_cast<float>(d.samples[static_cast<std::size_t>(k.pixel)]) / units;
    };
    if (params.depth_band > 0.0f) {
        std::vector<float> central;
        for (const Kept& k : kept) {
            if (4 * k.u >= width && 4 * k.u < 3 * width && 4 * k.v >= height &&
                4 * k.v < 3 * height) {
                central.push_back(static_cast<float>(d.samples[static_cast<std::size_t>(k.pixel)]));
            }
        }
        if (central.empty()) {
            for (const Kept& k : kept) {
                central.push_back(static_cast<float>(d.samples[static_cast<std::size_t>(k.pixel)]));
            }
        }
        const float centre = LowerMedian(central) / units;
        std::erase_if(kept, [&](const Kept& k) {
            return std::abs(depth_of(k) - centre) > params.depth_band;
        });
    }

    // X = (U - cx) Z / fx as ((U - cx) / fx) Z, the factors once per column and row.
    std::vector<float> column(static_cast<std::size_t>(width)),
        row(static_cast<std::size_t>(height));
    for (int u = 0; u < width; ++u) {
        column[static_cast<std::size_t>(u)] =
            (static_cast<float>(corner.x + u) - params.cx) / params.fx;
    }
    for (int v = 0; v < height; ++v) {
        row[static_cast<std::size_t>(v)] =
            (static_cast<float>(corner.y + v) - params.cy) / params.fy;
    }
    const std::size_t n = kept.size();
    PointCloud cloud;
    cloud.points.resize(n);
    cloud.colours.resize(n);
    cloud.image_coords.resize(n);
    const std::size_t cch = static_cast<std::size_t>(c.channels);
    const std::size_t green = cch == 3 ? 1 : 0, blue = cch == 3 ? 2 : 0;
    const int shift = c.bit_depth == 16 ? 8 : 0;  // 16-bit colour keeps its high byte
    const bool pcd_frame = params.frame == CropFrame::kWrgbdPcd;
    for (std::size_t j = 0; j < n; ++j) {
        const Kept& k = kept[j];
        const std::size_t p = static_cast<std::size_t>(k.pixel);
        const float z = depth_of(k);
        const float x = column[static_cast<std::size_t>(k.u)] * z;
        const float y = row[static_cast<std::size_t>(k.v)] * z;
        cloud.points[j] = pcd_frame ? Eigen::Vector3f(x, z, -y) : Eigen::Vector3f(x, y, z);
        const std::uint16_t* rgb = &c.samples[p * cch];  // grey colour crops: grey points
        cloud.colours[j] = {static_cast<std::uint8_t>(rgb[0] >> shift),
                            static_cast<std::uint8_t>(rgb[green] >> shift),
                            static_cast<std::uint8_t>(rgb[blue] >> shift)};
        cloud.image_coords[j] = Eigen::Vector2i(corner.x + k.u, corner.y + k.v);
    }
    if (height > 1) {
        cloud.width = width;
        cloud.height = height;
        cloud.pixel.resize(n);
        for (std::size_t j = 0; j < n; ++j) cloud.pixel[j] = kept[j].pixel;
    } else {
        cloud.width = static_cast<int>(n);
        cloud.height = 1;
    }
    return cloud;
}

}  // namespace oe3d::io
