// A global colour descriptor of a view: the histogram of its points' colours (issue 7; the
// colour channel added beside the paper's shape-only features), in one of three colour spaces
// with a number of bins per channel (issue 12):
//   hsv (the default, 8 x 3 x 3 = 72 bins): hue in [0, 360) degrees cut into equal bins (hue 0
//       when the colour is a grey), saturation and value in [0, 1] into equal bins, the top
//       edge falling in the last bin;
//   rgb: each 8-bit channel into equal bins, bin = c * bins / 256;
//   lab: CIE L*a*b* of the sRGB colour (IEC 61966-2-1 transfer function, the sRGB-to-XYZ
//       matrix and the D65 white (0.95047, 1, 1.08883)), L* in [0, 100], a* in [-87, 99) and
//       b* in [-108, 95) (the sRGB gamut: a* -86.2 .. 98.2, b* -107.9 .. 94.5) into equal bins.
// Bin index = (bin0 * bins[1] + bin1) * bins[2] + bin2 over the channels in the order above.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "oe3d/core/types.h"
#include "oe3d/io/point_cloud.h"

namespace oe3d::features {

enum class ColourSpace { kHsv, kRgb, kLab };

// "hsv", "rgb", "lab".
const char* ColourSpaceName(ColourSpace space);
// Throws InvalidArgument naming `what` for any other text.
ColourSpace ParseColourSpace(std::string_view what, std::string_view text);

struct ColourParams {
    ColourSpace space = ColourSpace::kHsv;
    std::array<int, 3> bins = {8, 3, 3};  // per channel, in the space's channel order

    int Size() const { return bins[0] * bins[1] * bins[2]; }
    // Throws InvalidArgument when a channel has fewer than 1 or more than 64 bins.
    void Validate() const;
    // "8x3x3".
    std::string BinsText() const;
    // Parses "AxBxC" into bins; throws InvalidArgument naming `what` otherwise.
    void SetBins(std::string_view what, std::string_view text);
    bool operator==(const ColourParams&) const = default;
};

// The default histogram (HSV 8 x 3 x 3), which every memory written before issue 12 holds.
inline constexpr int kHueBins = 8;
inline constexpr int kSaturationBins = 3;
inline constexpr int kValueBins = 3;
inline constexpr int kColourBins = kHueBins * kSaturationBins * kValueBins;

// CIE L*a*b* (D65) of an 8-bit sRGB colour: L* in [0, 100].
std::array<double, 3> SrgbToLab(const std::array<std::uint8_t, 3>& rgb);

// The histogram bin of one RGB colour (0 .. params.Size() - 1).
int ColourBin(const std::array<std::uint8_t, 3>& rgb, const ColourParams& params);
int ColourBin(const std::array<std::uint8_t, 3>& rgb);  // default params

// Dim: (params.Size()) summing to 1 over all the cloud's points; empty when the cloud has no
// colour or no points.
Vector ColourHistogram(const io::PointCloud& cloud, const ColourParams& params);
Vector ColourHistogram(const io::PointCloud& cloud);  // default params

}  // namespace oe3d::features
