#include "oe3d/features/colour.h"

#include <algorithm>
#include <cmath>

namespace oe3d::features {

int ColourBin(const std::array<std::uint8_t, 3>& rgb) {
    const int r = rgb[0], g = rgb[1], b = rgb[2];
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
    const auto bin = [](double x, int bins) {
        return std::clamp(static_cast<int>(std::floor(x * bins)), 0, bins - 1);
    };
    const int h = bin(hue / 360.0, kHueBins);
    const int s = bin(saturation, kSaturationBins);
    const int v = bin(value, kValueBins);
    return (h * kSaturationBins + s) * kValueBins + v;
}

Vector ColourHistogram(const io::PointCloud& cloud) {
    if (!cloud.has_colour() || cloud.colours.empty()) return {};
    std::array<std::size_t, kColourBins> counts{};
    for (const auto& rgb : cloud.colours) ++counts[static_cast<std::size_t>(ColourBin(rgb))];
    Vector histogram(kColourBins);
    const double total = static_cast<double>(cloud.colours.size());
    for (int i = 0; i < kColourBins; ++i) {
        histogram(i) =
            static_cast<float>(static_cast<double>(counts[static_cast<std::size_t>(i)]) / total);
    }
    return histogram;
}

}  // namespace oe3d::features
