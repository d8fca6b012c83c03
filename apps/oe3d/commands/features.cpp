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

#include "agent_options.h"
#include "command.h"
#include "oe3d/core/error.h"
#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"

namespace oe3d::cli {
namespace {

struct Options {
    std::string view;
    std::string out;
    int threads = 1;
    AgentOptions params;  // the feature fields of the agent's parameters
};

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
    features::FeatureParams params = options.params.Params().features;
    params.threads = options.threads;
    params.Validate();
    const io::PointCloud cloud = io::LoadCloud(options.view);
    features::ViewFeatures view;
    try {
        view = features::ExtractFeatures(cloud, params);
    } catch (const InvalidInput& error) {
        throw InvalidInput(options.view + ": " + error.what());
    }
    WriteOut(options.out, ToCsv(view));
    return 0;
}

std::function<int()> Setup(CLI::App& app) {
    auto options = std::make_shared<Options>();
    app.add_option("VIEW", options->view, "Point cloud file (.pcd or .ply)")->required();
    app.add_option("--out", options->out, "Output CSV file, or - for standard output")->required();
    app.add_option("--threads", options->threads, "Threads (0 = all cores)")->capture_default_str();
    // The feature parameters, spelled as in every other command (voxel_size -> --voxel-size),
    // but those of the ESF and colour channels: the CSV holds keypoints and spin images only.
    options->params.Add(
        app, AgentOptions::Fields::kFeatures,
        {"threads", "esf", "esf_samples", "esf_seed", "colour_space", "colour_bins"});
    SetExample(app, "oe3d features milk.pcd --out milk.csv --voxel-size 0.02 --image-width 8");
    return [options]() { return Run(*options); };
}

}  // namespace

OE3D_COMMAND("features", "Keypoints and spin images of one view as CSV (paper section III-A)",
             Setup);

}  // namespace oe3d::cli
