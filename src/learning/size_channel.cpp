// The size channel: |log r_a - log r_b| of the views' radii (ViewFeatures::radius), which the
// shape histograms are blind to. A radius not measured is kept as 0, which adds nothing.
#include <cmath>
#include <cstdint>

#include "channel.h"

namespace oe3d::learning::detail {
namespace {

Vector Radius(const features::ViewFeatures& view) {
    Vector radius(1);
    radius[0] = features::RadiusMeasured(view.radius) ? view.radius : 0.0f;
    return radius;
}

std::optional<double> LogRatio(const Vector& a, const Vector& b) {
    if (!features::RadiusMeasured(a[0]) || !features::RadiusMeasured(b[0])) return std::nullopt;
    return std::abs(std::log(static_cast<double>(a[0])) - std::log(static_cast<double>(b[0])));
}

void Encode(const Vector& radius, ByteWriter& out) { out.Put<float>(radius[0]); }

Vector Decode(ByteReader& in) {
    Vector radius(1);
    radius[0] = in.Get<float>();
    if (!features::RadiusStorable(radius[0])) in.Fail("a radius that is negative or not finite");
    return radius;
}

}  // namespace

constinit const Channel kSizeChannel = {
    "size", &AgentParams::size_weight, false, {}, Radius, LogRatio, Encode, Decode,
};

}  // namespace oe3d::learning::detail
