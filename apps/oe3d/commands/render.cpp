// `oe3d render MESH --out DIR [--views N] [--seed S] [--elevation MIN:MAX] [--distance MIN:MAX]
// [--scale S] [--up z|y] [--no-noise] [--no-colour] [intrinsics]`: partial views of a mesh
// (.obj or .ply) resting on a table, as a Kinect would see them (camera/depth_camera.h).
//
// The mesh is turned z-up (--up y), scaled to metres and placed on the table (PlaceOnTable);
// N viewpoints are drawn around the centre of its bounding box (SampleViewpoints with --seed),
// and view i is rendered with the noise seed Rng(seed).Fork(i).Next(). Each view is written as
// DIR/<stem>_<i>.pcd (binary PCD, VIEWPOINT the camera's pose), and DIR/<stem>_views.json lists
// every view: its file, viewpoint, noise seed and points. The views are rendered in parallel
// (--threads, default every core); the files are the same whatever the thread count.
//
// A view in which no point of the mesh is measured (the mesh out of sight, or every return
// lost to the sensor's range) has no file: the manifest gives it "file": null and 0 points,
// and a note on standard error says so. When no view sees the mesh the command fails (exit 1)
// having written no file.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "command.h"
#include "oe3d/camera/depth_camera.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/core/random.h"
#include "oe3d/core/text.h"
#include "oe3d/evaluation/json_files.h"
#include "oe3d/io/mesh.h"
#include "oe3d/io/pcd.h"

namespace oe3d::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Options {
    std::string mesh;
    std::string out;
    int views = 10;
    std::uint64_t seed = 1;
    std::string elevation = "15:75";
    std::string distance = "0.6:1.5";
    double scale = 1.0;
    std::string up = "z";
    bool no_noise = false;
    bool no_colour = false;
    int threads = 0;
    camera::Intrinsics intrinsics;
    CLI::Option* cx_option = nullptr;
    CLI::Option* cy_option = nullptr;
};

// "MIN:MAX" as two numbers.
std::pair<double, double> ParseRange(const std::string& option, const std::string& text) {
    const auto colon = text.find(':');
    if (colon == std::string::npos) {
        throw InvalidArgument(option + " " + Quoted(text) + ": expected MIN:MAX");
    }
    return {ParseNumber<double>(option + " MIN", text.substr(0, colon)),
            ParseNumber<double>(option + " MAX", text.substr(colon + 1))};
}

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

int Run(const Options& options) {
    if (options.views < 1 || options.views > 100000) {
        throw InvalidArgument("--views " + std::to_string(options.views) +
                              ": must be in 1..100000");
    }
    if (options.threads < 0 || options.threads > 1024) {
        throw InvalidArgument("--threads " + std::to_string(options.threads) +
                              ": must be in 0..1024");
    }
    camera::ViewpointRange range;
    std::tie(range.min_elevation_deg, range.max_elevation_deg) =
        ParseRange("--elevation", options.elevation);
    std::tie(range.min_distance, range.max_distance) = ParseRange("--distance", options.distance);
    if (!(range.min_elevation_deg > 0.0 && range.min_elevation_deg <= range.max_elevation_deg &&
          range.max_elevation_deg <= 90.0)) {
        throw InvalidArgument("--elevation " + options.elevation +
                              ": must be MIN:MAX degrees with 0 < MIN <= MAX <= 90");
    }
    if (!(range.min_distance > 0.0 && range.min_distance <= range.max_distance &&
          range.max_distance <= 100.0)) {
        throw InvalidArgument("--distance " + options.distance +
                              ": must be MIN:MAX metres with 0 < MIN <= MAX <= 100");
    }
    if (options.up != "z" && options.up != "y") {
        throw InvalidArgument("--up " + Quoted(options.up) + ": must be z or y");
    }
    if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
        throw InvalidArgument("--scale " + NumberText(options.scale) + ": must be finite and > 0");
    }
    camera::RenderParams params;
    params.intrinsics = options.intrinsics;
    if (options.cx_option->count() == 0) params.intrinsics.cx = params.intrinsics.width / 2.0;
    if (options.cy_option->count() == 0) params.intrinsics.cy = params.intrinsics.height / 2.0;
    params.noise.enabled = !options.no_noise;
    params.colour = !options.no_colour;
    params.Validate();

    io::TriangleMesh mesh = io::LoadMesh(options.mesh);
    if (options.up == "y") mesh = camera::YUpToZUp(std::move(mesh));
    try {
        mesh = camera::PlaceOnTable(std::move(mesh), options.scale);
    } catch (const InvalidInput& error) {
        throw InvalidInput(options.mesh + ": " + error.what());
    }
    const auto [low, high] = mesh.Bounds();
    const Eigen::Vector3d target(0.0, 0.0, 0.5 * static_cast<double>(high.z()));
    std::unique_ptr<camera::DepthCamera> depth_camera;
    try {
        depth_camera = std::make_unique<camera::DepthCamera>(mesh, params);
    } catch (const InvalidInput& error) {
        throw InvalidInput(options.mesh + ": " + error.what());
    }
    const auto viewpoints = camera::SampleViewpoints(range, target, options.views, options.seed);

    const fs::path out = options.out;
    std::error_code error;
    fs::create_directories(out, error);
    if (error) throw IoError(out.string() + ": cannot create folder: " + error.message());
    const std::string stem = fs::path(options.mesh).stem().string();
    const auto view_seed = [&](std::size_t i) { return Rng(options.seed).Fork(i).Next(); };
    const auto file_of = [&](std::size_t i) {
        return out / (stem + "_" + std::to_string(i) + ".pcd");
    };

    // Only a view with points is written, so a mesh no view sees leaves no file behind.
    const std::size_t n = viewpoints.size();
    std::vector<std::size_t> points(n, 0);
    ParallelForDynamic(n, options.threads, [&](std::size_t i) {
        const io::PointCloud cloud = depth_camera->Render(viewpoints[i], view_seed(i));
        points[i] = cloud.size();
        if (!cloud.empty()) io::SavePcd(file_of(i), cloud, io::PcdEncoding::kBinary);
    });
    std::size_t seen = 0;
    std::size_t total = 0;
    for (const std::size_t count : points) {
        seen += count > 0 ? 1 : 0;
        total += count;
    }
    if (seen == 0) {
        throw InvalidInput(options.mesh + ": no point of the mesh in any of the " +
                           std::to_string(n) + " views (is --scale right? the mesh is " +
                           NumberText(static_cast<double>(high.z())) + " m tall)");
    }

    json views = json::array();
    for (std::size_t i = 0; i < n; ++i) {
        const bool written = points[i] > 0;
        if (!written) {
            Note("render: " + options.mesh + " view " + std::to_string(i) +
                 " measured no point of the mesh; no file written");
        }
        views.push_back({{"view", i},
                         {"file", written ? json(file_of(i).filename().string()) : json(nullptr)},
                         {"eye", Vec(viewpoints[i].eye)},
                         {"target", Vec(viewpoints[i].target)},
                         {"seed", view_seed(i)},
                         {"points", points[i]}});
    }
    const camera::Intrinsics& in = params.intrinsics;
    const json manifest = {{"format_version", 1},
                           {"mesh", options.mesh},
                           {"scale", options.scale},
                           {"up", options.up},
                           {"seed", options.seed},
                           {"noise", params.noise.enabled},
                           {"colour", params.colour},
                           {"intrinsics",
                            {{"width", in.width},
                             {"height", in.height},
                             {"fx", in.fx},
                             {"fy", in.fy},
                             {"cx", in.cx},
                             {"cy", in.cy}}},
                           {"elevation_deg", {range.min_elevation_deg, range.max_elevation_deg}},
                           {"distance", {range.min_distance, range.max_distance}},
                           {"size", Vec((high - low).cast<double>())},
                           {"views", views}};
    const fs::path manifest_file = out / (stem + "_views.json");
    evaluation::WriteJson(manifest_file, manifest);
    std::printf("%s: %zu views, %zu written to %s (%zu points), manifest %s\n",
                options.mesh.c_str(), n, seen, out.string().c_str(), total,
                manifest_file.string().c_str());
    return 0;
}

std::function<int()> Setup(CLI::App& app) {
    auto options = std::make_shared<Options>();
    app.add_option("MESH", options->mesh, "Mesh file (.obj with its .mtl, or .ply)")->required();
    app.add_option("--out", options->out, "Folder for the views and the manifest")->required();
    app.add_option("--views", options->views, "Number of views")->capture_default_str();
    app.add_option("--seed", options->seed, "Seed of every random choice (viewpoints, noise)")
        ->capture_default_str();
    app.add_option("--elevation", options->elevation,
                   "Camera elevation above the table, degrees, MIN:MAX in (0, 90]")
        ->capture_default_str();
    app.add_option("--distance", options->distance,
                   "Camera distance from the mesh's centre, metres, MIN:MAX")
        ->capture_default_str();
    app.add_option("--scale", options->scale,
                   "Metres per model unit (0.01 for a model in centimetres)")
        ->capture_default_str();
    app.add_option("--up", options->up, "The model's up axis: z, or y (turned z-up)")
        ->capture_default_str();
    app.add_flag("--no-noise", options->no_noise,
                 "An ideal camera: exact depth at every covered pixel, no range limits");
    app.add_flag("--no-colour", options->no_colour, "Points without colours");
    app.add_option("--threads", options->threads, "Threads (0 = all cores)")->capture_default_str();
    auto& in = options->intrinsics;
    app.add_option("--width", in.width, "Image width, pixels")->capture_default_str();
    app.add_option("--height", in.height, "Image height, pixels")->capture_default_str();
    app.add_option("--fx", in.fx, "Focal length along x, pixels")->capture_default_str();
    app.add_option("--fy", in.fy, "Focal length along y, pixels")->capture_default_str();
    options->cx_option = app.add_option("--cx", in.cx, "Principal point x (default width / 2)");
    options->cy_option = app.add_option("--cy", in.cy, "Principal point y (default height / 2)");
    SetExample(app, "oe3d render chair.obj --out views --views 20 --scale 0.01 --up y --seed 3");
    return [options]() { return Run(*options); };
}

}  // namespace

OE3D_COMMAND("render", "Views of a mesh on a table by a virtual Kinect (PCD files)", Setup);

}  // namespace oe3d::cli
