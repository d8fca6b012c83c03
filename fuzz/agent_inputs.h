// The input layout of the agent fuzz targets, shared by the targets and the seed generator
// (make_agent_seeds.cpp), so that the seeds are real Agent::Save / SaveCaches bytes.
//
// An input is a sequence of blobs: each but the last is a little-endian uint32 length and that
// many bytes (cut short at the end of the input), the last is whatever is left.
//   oe3d_agent_load_fuzz    [state][views]          Agent::Load(state, views)
//   oe3d_agent_caches_fuzz  [counts][state][caches] Agent::LoadWithoutFeatures(state, caches,
//                                                   counts), counts = one byte per category
// views is the instances' features as the memory hands them to Agent::Load: uint64 categories,
// then per category uint64 instances, then per instance its spin images (ByteWriter::PutMatrix)
// and colour histogram (PutVector).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/features/features.h"

namespace oe3d::fuzz {

using Bytes = std::span<const std::uint8_t>;
using Views = std::vector<std::vector<features::ViewFeatures>>;

inline std::vector<Bytes> SplitBlobs(Bytes data, int count) {
    std::vector<Bytes> blobs;
    for (int b = 0; b + 1 < count; ++b) {
        std::uint32_t length = 0;
        const std::size_t prefix = std::min(data.size(), sizeof(length));
        std::memcpy(&length, data.data(), prefix);
        data = data.subspan(prefix);
        const std::size_t size = std::min<std::size_t>(length, data.size());
        blobs.push_back(data.first(size));
        data = data.subspan(size);
    }
    blobs.push_back(data);
    return blobs;
}

inline void PutBlobs(std::vector<std::uint8_t>& out, const std::vector<Bytes>& blobs) {
    for (std::size_t b = 0; b < blobs.size(); ++b) {
        if (b + 1 < blobs.size()) {
            const auto length = static_cast<std::uint32_t>(blobs[b].size());
            const auto* p = reinterpret_cast<const std::uint8_t*>(&length);
            out.insert(out.end(), p, p + sizeof(length));
        }
        out.insert(out.end(), blobs[b].begin(), blobs[b].end());
    }
}

inline void PutViews(ByteWriter& out, const Views& views) {
    out.Put<std::uint64_t>(views.size());
    for (const auto& category : views) {
        out.Put<std::uint64_t>(category.size());
        for (const auto& view : category) {
            out.PutMatrix(view.spin_images);
            out.PutVector(view.colour);
        }
    }
}

// Throws FormatError for bytes PutViews did not write.
inline Views GetViews(Bytes bytes) {
    ByteReader in(bytes, "views");
    const auto categories = in.Get<std::uint64_t>();
    if (categories > bytes.size()) in.Fail("more categories than bytes");
    Views views(static_cast<std::size_t>(categories));
    for (auto& category : views) {
        const auto instances = in.Get<std::uint64_t>();
        if (instances > bytes.size()) in.Fail("more instances than bytes");
        category.resize(static_cast<std::size_t>(instances));
        for (auto& view : category) {
            view.spin_images = in.GetMatrix();
            view.colour = in.GetVector();
        }
    }
    in.ExpectEnd();
    return views;
}

}  // namespace oe3d::fuzz
