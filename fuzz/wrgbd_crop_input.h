// The input layout of the Washington RGB-D crop fuzz target (wrgbd_crop_fuzz.cpp), shared with
// its seed generator (make_crop_seeds.cpp) and the regression replay (tests/io/
// regressions_test.cpp):
//   [options: 1 byte][loc][depth][colour][mask]
// loc, depth and colour are each a little-endian uint32 length and that many bytes (cut short
// at the end of the input); the mask is whatever is left, and no mask when nothing is. Options:
// bit 0 sets depth_band = 0.15 m, bit 1 the dataset's PCD frame, bit 2 use_mask = false.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "oe3d/io/wrgbd_crop.h"

namespace oe3d::fuzz {

struct CropInput {
    io::WrgbdCropBytes bytes;
    io::WrgbdCropParams params;
};

inline CropInput SplitCropInput(std::span<const std::uint8_t> data) {
    CropInput input;
    std::uint8_t options = 0;
    if (!data.empty()) {
        options = data[0];
        data = data.subspan(1);
    }
    std::span<const std::uint8_t> parts[3];
    for (auto& part : parts) {
        std::uint32_t length = 0;
        const std::size_t prefix = std::min(data.size(), sizeof(length));
        std::memcpy(&length, data.data(), prefix);
        data = data.subspan(prefix);
        part = data.first(std::min<std::size_t>(length, data.size()));
        data = data.subspan(part.size());
    }
    input.bytes.loc = parts[0];
    input.bytes.depth = parts[1];
    input.bytes.colour = parts[2];
    if (!data.empty()) input.bytes.mask = data;
    input.bytes.names = {"fuzz_depthcrop.png", "fuzz_crop.png", "fuzz_maskcrop.png",
                         "fuzz_loc.txt"};
    if (options & 1) input.params.depth_band = 0.15f;
    if (options & 2) input.params.frame = io::CropFrame::kWrgbdPcd;
    if (options & 4) input.params.use_mask = false;
    if (!input.params.use_mask) input.bytes.mask.reset();
    return input;
}

inline std::vector<std::uint8_t> JoinCropInput(std::uint8_t options,
                                               std::span<const std::uint8_t> loc,
                                               std::span<const std::uint8_t> depth,
                                               std::span<const std::uint8_t> colour,
                                               std::span<const std::uint8_t> mask) {
    std::vector<std::uint8_t> out{options};
    for (const auto part : {loc, depth, colour}) {
        const auto length = static_cast<std::uint32_t>(part.size());
        const auto* p = reinterpret_cast<const std::uint8_t*>(&length);
        out.insert(out.end(), p, p + sizeof(length));
        out.insert(out.end(), part.begin(), part.end());
    }
    out.insert(out.end(), mask.begin(), mask.end());
    return out;
}

}  // namespace oe3d::fuzz
