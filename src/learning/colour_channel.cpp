// The colour channel: chi-squared between the views' colour histograms (features/colour.h).
#include "channel.h"

namespace oe3d::learning::detail {
namespace {

constexpr std::string_view kFeatureFields[] = {"colour_space", "colour_bins"};

}  // namespace

constinit const Channel kColourChannel = {
    "colour",
    &AgentParams::colour_weight,
    false,
    kFeatureFields,
    [](const features::ViewFeatures& view) { return view.colour; },
    HistogramChiSquared,
    EncodeHistogram,
    [](ByteReader& in) { return DecodeHistogram(in, "colour"); },
};

}  // namespace oe3d::learning::detail
