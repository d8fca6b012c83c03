// The ESF channel: chi-squared between the views' ESF histograms (features/esf.h).
#include "channel.h"

namespace oe3d::learning::detail {

constinit const Channel kEsfChannel = {
    "esf",
    &AgentParams::esf_weight,
    true,
    {},  // esf_samples and esf_seed are read wherever ESF is (RejectIgnored)
    [](const features::ViewFeatures& view) { return view.esf; },
    HistogramChiSquared,
    EncodeHistogram,
    [](ByteReader& in) { return DecodeHistogram(in, "ESF"); },
};

}  // namespace oe3d::learning::detail
