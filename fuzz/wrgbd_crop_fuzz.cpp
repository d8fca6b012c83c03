// libFuzzer target: ParseWrgbdCrop (PNG decoding with libpng, the loc text, the mask and the
// depth band) on arbitrary inputs laid out as wrgbd_crop_input.h says, must return a cloud or
// throw an oe3d::Error; anything else (a crash, a sanitizer report, another exception, a huge
// allocation) is a bug.
#include <cstddef>
#include <cstdint>

#include "oe3d/core/error.h"
#include "wrgbd_crop_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const oe3d::fuzz::CropInput input = oe3d::fuzz::SplitCropInput({data, size});
    try {
        const oe3d::io::PointCloud cloud = oe3d::io::ParseWrgbdCrop(input.bytes, input.params);
        // The data contract, and what the reader promises: no empty cloud, pixels in the grid.
        if (cloud.empty()) __builtin_trap();
        if (cloud.colours.size() != cloud.size() || cloud.image_coords.size() != cloud.size()) {
            __builtin_trap();
        }
        if (cloud.organized() && cloud.pixel.size() != cloud.size()) __builtin_trap();
        for (const std::int32_t pixel : cloud.pixel) {
            if (pixel < 0 || pixel >= cloud.width * cloud.height) __builtin_trap();
        }
        const bool pcd_frame = input.params.frame == oe3d::io::CropFrame::kWrgbdPcd;
        for (const auto& point : cloud.points) {
            const float depth = pcd_frame ? point.y() : point.z();
            if (!point.allFinite() || !(depth > 0.0f)) __builtin_trap();
        }
    } catch (const oe3d::Error&) {
    }
    return 0;
}
