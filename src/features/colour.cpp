#include "oe3d/features/colour.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <vector>

#include "core/param_table.h"
#include "oe3d/core/error.h"
#include "oe3d/core/text.h"

namespace oe3d::features {
namespace {

constexpr int kMaxChannelBins = 64;

int Bin(double x, int bins) {  // x in [0, 1]
    return std::clamp(static_cast<int>(std::floor(x * bins)), 0, bins - 1);
}

int Index(const std::array<int, 3>& bin, const std::array<int, 3>& bins) {
    return (bin[0] * bins[1] + bin[1]) * bins[2] + bin[2];
}

int HsvBin(int r, int g, int b, const std::array<int, 3>& bins) {
    const int max = std::max({r, g, b});
    const int min = std::min({r, g, b});
    const int delta = max - min;
    double hue = 0.0;  // degrees in [0, 360)
    if (delta > 0) {
        if (max == r) {
            hue = 60.0 * static_cast<double>(g - b) / delta;
            if (hue < 0.0) hue += 360.0;
        } else if (max == g) {
            hue = 60.0 * (static_cast<double>(b - r) / delta + 2.0);
        } else {
            hue = 60.0 * (static_cast<double>(r - g) / delta + 4.0);
        }
    }
    const double saturation = max == 0 ? 0.0 : static_cast<double>(delta) / max;
    const double value = max / 255.0;
    return Index({Bin(hue / 360.0, bins[0]), Bin(saturation, bins[1]), Bin(value, bins[2])}, bins);
}

int RgbBin(int r, int g, int b, const std::array<int, 3>& bins) {
    return Index({r * bins[0] / 256, g * bins[1] / 256, b * bins[2] / 256}, bins);
}

// sRGB (IEC 61966-2-1) 8-bit value -> linear, for the 256 values.
const std::array<double, 256>& Linear() {
    static const std::array<double, 256> table = [] {
        std::array<double, 256> t{};
        for (int i = 0; i < 256; ++i) {
            const double v = i / 255.0;
            t[std::size_t(i)] = v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
        }
        return t;
    }();
    return table;
}

double LabF(double t) {
    constexpr double d = 6.0 / 29.0;
    return t > d * d * d ? std::cbrt(t) : t / (3.0 * d * d) + 4.0 / 29.0;
}

constexpr double kLabA[2] = {-87.0, 99.0};
constexpr double kLabB[2] = {-108.0, 95.0};

int LabBin(int r, int g, int b, const std::array<int, 3>& bins) {
    const std::array<double, 3> lab =
        SrgbToLab({std::uint8_t(r), std::uint8_t(g), std::uint8_t(b)});
    return Index(
        {Bin(lab[0] / 100.0, bins[0]), Bin((lab[1] - kLabA[0]) / (kLabA[1] - kLabA[0]), bins[1]),
         Bin((lab[2] - kLabB[0]) / (kLabB[1] - kLabB[0]), bins[2])},
        bins);
}

}  // namespace

std::array<double, 3> SrgbToLab(const std::array<std::uint8_t, 3>& rgb) {
    const auto& linear = Linear();
    const double r = linear[rgb[0]], g = linear[rgb[1]], b = linear[rgb[2]];
    // sRGB -> XYZ (D65), then relative to the D65 white.
    const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
    const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
    const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
    const double fx = LabF(x), fy = LabF(y), fz = LabF(z);
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

namespace {

constexpr oe3d::detail::EnumName<ColourSpace> kColourSpaces[] = {
    {ColourSpace::kHsv, "hsv"},
    {ColourSpace::kRgb, "rgb"},
    {ColourSpace::kLab, "lab"},
};

}  // namespace

const char* ColourSpaceName(ColourSpace space) {
    return oe3d::detail::NameOf(kColourSpaces, space);
}

ColourSpace ParseColourSpace(std::string_view what, std::string_view text) {
    return oe3d::detail::ParseName(kColourSpaces, what, text);
}

void ColourParams::Validate() const {
    for (const int b : bins) {
        if (b < 1 || b > kMaxChannelBins) {
            throw InvalidArgument("feature parameter colour_bins = " + BinsText() +
                                  ": each channel needs 1..64 bins");
        }
    }
    if (!oe3d::detail::IsNamed(kColourSpaces, space)) {
        throw InvalidArgument("feature parameter colour_space: unknown value");
    }
}

std::string ColourParams::BinsText() const {
    return std::to_string(bins[0]) + "x" + std::to_string(bins[1]) + "x" + std::to_string(bins[2]);
}

void ColourParams::SetBins(std::string_view what, std::string_view text) {
    std::array<int, 3> parsed{};
    const char* p = text.data();
    const char* end = text.data() + text.size();
    for (int k = 0; k < 3; ++k) {
        const auto result = std::from_chars(p, end, parsed[std::size_t(k)]);
        bool ok = result.ec == std::errc() && result.ptr != p;
        p = result.ptr;
        if (ok && k < 2) ok = p != end && *p++ == 'x';
        if (!ok) {
            throw InvalidArgument(std::string(what) + ": " + Quoted(text) +
                                  " is not three bin counts like 8x3x3");
        }
    }
    if (p != end) {
        throw InvalidArgument(std::string(what) + ": " + Quoted(text) +
                              " is not three bin counts like 8x3x3");
    }
    bins = parsed;
}

int ColourBin(const std::array<std::uint8_t, 3>& rgb, const ColourParams& params) {
    const int r = rgb[0], g = rgb[1], b = rgb[2];
    switch (params.space) {
        case ColourSpace::kRgb:
            return RgbBin(r, g, b, params.bins);
        case ColourSpace::kLab:
            return LabBin(r, g, b, params.bins);
        case ColourSpace::kHsv:
            break;
    }
    return HsvBin(r, g, b, params.bins);
}

int ColourBin(const std::array<std::uint8_t, 3>& rgb) { return ColourBin(rgb, ColourParams{}); }

Vector ColourHistogram(const io::PointCloud& cloud, const ColourParams& params) {
    params.Validate();
    if (!cloud.has_colour() || cloud.colours.empty()) return {};
    const int size = params.Size();
    std::vector<std::size_t> counts(static_cast<std::size_t>(size), 0);
    for (const auto& rgb : cloud.colours)
        ++counts[static_cast<std::size_t>(ColourBin(rgb, params))];
    Vector histogram(size);
    const double total = static_cast<double>(cloud.colours.size());
    for (int i = 0; i < size; ++i) {
        histogram(i) =
            static_cast<float>(static_cast<double>(counts[static_cast<std::size_t>(i)]) / total);
    }
    return histogram;
}

Vector ColourHistogram(const io::PointCloud& cloud) {
    return ColourHistogram(cloud, ColourParams{});
}

}  // namespace oe3d::features
