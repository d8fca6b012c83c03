// Writes the seed corpus of the Washington RGB-D crop fuzz target: small synthetic views made
// here with libpng (16-bit depth with holes, RGB / grey / RGBA colour, interlaced images, 8- and
// 16-bit masks, and a few bad ones: 8-bit depth, a mask of another size, malformed loc text),
// plus the real fixture views when the data folder is given. Laid out as wrgbd_crop_input.h
// says. scripts/fuzz runs it before fuzzing (seeds go to build-fuzz, never beside the data):
//   oe3d_make_crop_seeds CORPUS_DIR [FIXTURES_DIR/wrgbd_crops]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "png_writer.h"
#include "wrgbd_crop_input.h"

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

Bytes Text(const std::string& text) { return Bytes(text.begin(), text.end()); }

Bytes ReadAll(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A synthetic object: a sphere cap at about 0.75 m in the middle of a w x h crop, 0 elsewhere.
Bytes Depth(int w, int h, int bit_depth = 16, int channels = 1, bool interlaced = false) {
    std::vector<std::uint16_t> samples(static_cast<std::size_t>(w * h * channels), 0);
    for (int v = 0; v < h; ++v) {
        for (int u = 0; u < w; ++u) {
            const double du = (u - w / 2.0) / (w / 2.0), dv = (v - h / 2.0) / (h / 2.0);
            const double r2 = du * du + dv * dv;
            if (r2 >= 0.8) continue;
            const int mm = static_cast<int>(750 - 40 * (1 - r2)) % (bit_depth == 16 ? 65536 : 256);
            for (int c = 0; c < channels; ++c) {
                samples[static_cast<std::size_t>((v * w + u) * channels + c)] =
                    static_cast<std::uint16_t>(mm);
            }
        }
    }
    return oe3d::testing::EncodePng(w, h, channels, bit_depth, samples, interlaced);
}

Bytes Image(int w, int h, int channels, int bit_depth, bool interlaced = false) {
    std::vector<std::uint16_t> samples(static_cast<std::size_t>(w * h * channels));
    for (std::size_t i = 0; i < samples.size(); ++i) {
        samples[i] = static_cast<std::uint16_t>((i * 37) % (bit_depth == 16 ? 65536 : 256));
    }
    return oe3d::testing::EncodePng(w, h, channels, bit_depth, samples, interlaced);
}

Bytes Mask(int w, int h, int bit_depth) {
    std::vector<std::uint16_t> samples(static_cast<std::size_t>(w * h), 0);
    for (int v = 0; v < h; ++v) {
        for (int u = w / 3; u < w; ++u) samples[static_cast<std::size_t>(v * w + u)] = 1;
    }
    return oe3d::testing::EncodePng(w, h, 1, bit_depth, samples);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2 && argc != 3) {
        std::fprintf(stderr, "usage: oe3d_make_crop_seeds CORPUS_DIR [FIXTURES/wrgbd_crops]\n");
        return 2;
    }
    const fs::path out = argv[1];
    fs::create_directories(out);
    int written = 0;
    const auto write = [&](const std::string& name, const Bytes& input) {
        std::ofstream(out / name, std::ios::binary)
            .write(reinterpret_cast<const char*>(input.data()), std::streamsize(input.size()));
        ++written;
    };
    using oe3d::fuzz::JoinCropInput;
    const Bytes loc = Text("300, 200");
    write("rgb", JoinCropInput(0, loc, Depth(24, 18), Image(24, 18, 3, 8), {}));
    write("rgb_band_pcd_frame",
          JoinCropInput(3, Text("0,0\n"), Depth(24, 18), Image(24, 18, 3, 8), {}));
    write("grey_interlaced",
          JoinCropInput(0, loc, Depth(17, 9, 16, 1, true), Image(17, 9, 1, 8, true), {}));
    write("rgba16", JoinCropInput(0, loc, Depth(12, 20), Image(12, 20, 4, 16), {}));
    write("mask8", JoinCropInput(0, loc, Depth(24, 18), Image(24, 18, 3, 8), Mask(24, 18, 8)));
    write("mask16_band",
          JoinCropInput(1, loc, Depth(24, 18), Image(24, 18, 3, 8), Mask(24, 18, 16)));
    write("mask_ignored",
          JoinCropInput(4, loc, Depth(24, 18), Image(24, 18, 3, 8), Mask(24, 18, 8)));
    write("one_row", JoinCropInput(0, loc, Depth(30, 1), Image(30, 1, 3, 8), {}));
    write("bad_depth8", JoinCropInput(0, loc, Depth(24, 18, 8), Image(24, 18, 3, 8), {}));
    write("bad_mask_size",
          JoinCropInput(0, loc, Depth(24, 18), Image(24, 18, 3, 8), Mask(23, 18, 8)));
    write("bad_loc", JoinCropInput(0, Text("300;x"), Depth(24, 18), Image(24, 18, 3, 8), {}));
    write("bad_outside", JoinCropInput(0, Text("630,470"), Depth(24, 18), Image(24, 18, 3, 8), {}));
    if (argc == 3) {  // the real views, when the data is there
        std::error_code error;
        for (const auto& entry : fs::recursive_directory_iterator(argv[2], error)) {
            const fs::path depth = entry.path();
            if (!oe3d::io::IsWrgbdDepthCrop(depth)) continue;
            const auto files = oe3d::io::WrgbdCropFilesOf(depth);
            write("real_" + depth.stem().string(),
                  JoinCropInput(0, ReadAll(files.loc), ReadAll(files.depth), ReadAll(files.colour),
                                {}));
        }
    }
    std::printf("oe3d_make_crop_seeds: %d seeds in %s\n", written, out.string().c_str());
    return 0;
}
