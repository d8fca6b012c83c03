// `oe3d features VIEW --out FILE.csv`: the paper's local features of one view (voxel-grid
// keypoints, spin images over the whole view) as CSV: a header `x,y,z,b0,...,b<bins-1>`, then
// one row per keypoint (its position, then its spin image), floats printed with %.9g.
// `--out -` writes to standard output.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>

#include "command.h"
#include "oe3d/core/error.h"
#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"

namespace oe3d::cli {
namespace {

struct Options {
    std::string view;
    std::string out;
    std::string keypoints = "centroid";
    features::FeatureParams params;
};

features::KeypointMode ParseKeypointMode(const std::string& text) {
    if (text == "centroid") return features::KeypointMode::kNearestToCentroid;
    if (text == "centre" || text == "center") return features::KeypointMode::kNearestToCentre;
    throw InvalidArgument("--keypoints " + text + ": expected centroid or centre");
}

// Formats the CSV in memory, so that a failing view never leaves half a file behind.
std::string ToCsv(const features::ViewFeatures& view) {
    std::string csv = "x,y,z";
    const Eigen::Index bins = view.spin_images.cols();
    for (Eigen::Index b = 0; b < bins; ++b) csv += ",b" + std::to_string(b);
    csv += '\n';
    char number[32];
    const auto append = [&](float value) {
        std::snprintf(number, sizeof number, "%.9g", static_cast<double>(value));
        csv += number;
    };
    for (Eigen::Index k = 0; k < view.keypoints.rows(); ++k) {
        for (int d = 0; d < 3; ++d) {
            if (d > 0) csv += ',';
            append(view.keypoints(k, d));
        }
        for (Eigen::Index b = 0; b < bins; ++b) {
            csv += ',';
            append(view.spin_images(k, b));
        }
        csv += '\n';
    }
    return csv;
}

void WriteOut(const std::string& path, const std::string& text) {
    if (path == "-") {
        if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() ||
            std::fflush(stdout) != 0) {
            throw IoError("standard output: write failed");
        }
        return;
    }
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (!file) throw IoError(path + ": cannot open for writing: " + std::strerror(errno));
    const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
    const bool closed = std::fclose(file) == 0;
    if (!written || !closed) throw IoError(path + ": write failed");
}

int Run(Options& options) {
    options.params.keypoint_mode = ParseKeypointMode(options.keypoints);
    options.params.Validate();
    const io::PointCloud cloud = io::LoadCloud(options.view);
    features::ViewFeatures view;
    try {
        view = features::ExtractFeatures(cloud, options.params);
    } catch (const InvalidInput& error) {
        throw InvalidInput(options.view + ": " + error.what());
    }
    WriteOut(options.out, ToCsv(view));
    return 0;
}

std::function<int()> Setup(CLI::App& app) {
    auto options = std::make_shared<Options>();
    auto& p = options->params;
    app.add_option("VIEW", options->view, "Point cloud file (.pcd or .ply)")->required();
    app.add_option("--out", options->out, "Output CSV file, or - for standard output")->required();
    app.add_option("--voxel-size", p.voxel_size, "Keypoint voxel size VS, metres")
        ->capture_default_str();
    app.add_option("--image-width", p.image_width, "Spin image width IW (IW+1 x 2IW+1 bins)")
        ->capture_default_str();
    app.add_option("--support-length", p.support_length, "Spin image support length SL, metres")
        ->capture_default_str();
    app.add_option("--normal-radius", p.normal_radius, "Normal estimation radius, metres")
        ->capture_default_str();
    app.add_option("--support-angle", p.support_angle_cos,
                   "Spin image support angle as a cosine in [0, 1] (0 = off)")
        ->capture_default_str();
    app.add_option("--keypoints", options->keypoints,
                   "Keypoint per voxel: nearest to the voxel's centroid or centre")
        ->capture_default_str();
    app.add_option("--threads", p.threads, "Threads (0 = all cores)")->capture_default_str();
    return [options]() { return Run(*options); };
}

}  // namespace

OE3D_COMMAND("features", "Keypoints and spin images of one view as CSV (paper section III-A)",
             Setup);

}  // namespace oe3d::cli
