// A global colour descriptor of a view: the HSV histogram of its points (issue 7; the colour
// channel added beside the paper's shape-only features).
//
// Bins: 8 hue x 3 saturation x 3 value = 72, index = (hue_bin * 3 + saturation_bin) * 3 +
// value_bin. Hue in [0, 360) degrees is cut into 45-degree bins (hue 0 when the colour is a
// grey); saturation and value in [0, 1] into thirds, the top edge falling in the last bin.
#pragma once

#include <array>
#include <cstdint>

#include "oe3d/core/types.h"
#include "oe3d/io/point_cloud.h"

namespace oe3d::features {

inline constexpr int kHueBins = 8;
inline constexpr int kSaturationBins = 3;
inline constexpr int kValueBins = 3;
inline constexpr int kColourBins = kHueBins * kSaturationBins * kValueBins;

// The histogram bin of one RGB colour (0 .. kColourBins - 1).
int ColourBin(const std::array<std::uint8_t, 3>& rgb);

// Dim: (kColourBins) summing to 1 over all the cloud's points; empty when the cloud has no
// colour or no points.
Vector ColourHistogram(const io::PointCloud& cloud);

}  // namespace oe3d::features
