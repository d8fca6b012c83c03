// What every channel shares (channel.h): the list's look-ups, the kept values, and the helpers
// of the channels over normalised histograms.
#include <cstring>

#include "channel.h"
#include "oe3d/representation/distance.h"

namespace oe3d::learning::detail {

const Channel* FindChannel(std::string_view name) {
    for (const Channel* channel : Channels()) {
        if (channel->name == name) return channel;
    }
    return nullptr;
}

std::vector<const Channel*> ChannelsOn(const AgentParams& params) {
    std::vector<const Channel*> on;
    for (const Channel* channel : Channels()) {
        if (params.*(channel->weight) > 0.0) on.push_back(channel);
    }
    return on;
}

void HeldChannel::Add(int c, const features::ViewFeatures& view) {
    if (c == static_cast<int>(values.size())) {
        values.emplace_back();
        encoded.emplace_back();
    }
    values[c].push_back(channel->value(view));
    ByteWriter out;
    channel->encode(values[c].back(), out);
    encoded[c].Append(out.bytes());
}

void HeldChannel::Erase(int c) {
    values.erase(values.begin() + c);
    encoded.erase(encoded.begin() + c);
}

void HeldChannel::Read(ByteReader& in, std::size_t count) {
    const std::size_t start = in.offset();
    std::vector<Vector> read(count);
    for (auto& value : read) value = channel->decode(in);
    values.push_back(std::move(read));
    encoded.push_back(in.KeepSince(start));
}

std::optional<double> HistogramChiSquared(const Vector& a, const Vector& b) {
    if (a.size() == 0 || b.size() != a.size()) return std::nullopt;
    return representation::ChiSquared({a.data(), std::size_t(a.size())},
                                      {b.data(), std::size_t(b.size())});
}

void EncodeHistogram(const Vector& histogram, ByteWriter& out) { out.PutVector(histogram); }

Vector DecodeHistogram(ByteReader& in, std::string_view what) {
    Vector histogram = in.GetVector();
    if (!representation::BinsInUnitRange({histogram.data(), std::size_t(histogram.size())})) {
        in.Fail("a " + std::string(what) + " histogram has a bin outside [0, 1]");
    }
    return histogram;
}

}  // namespace oe3d::learning::detail
