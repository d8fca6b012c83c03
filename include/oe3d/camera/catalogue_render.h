// An object-view data set rendered from the catalogue table (io/furniture_catalog.h): every
// chosen model of Debian's Sweet Home 3D furniture seen by the virtual depth camera
// (depth_camera.h) from several viewpoints, written in the layout every other command reads
// (io/dataset.h), so that the open-ended protocol (Kasaei 2019, section V-C, Table III) can
// run on more categories than any recorded data set has.
//
// Layout written:
//   OUT/<category>/<category>_<k>/<category>_<k>_<view>.pcd   one folder per physical object
//                                                               (k = 1.. in the table's order,
//                                                               view = 1..V), binary_compressed
//   OUT/manifest.tsv   one line per view: the view, catalogue, model, category, size class,
//                      object, the camera's eye and target, the noise seed, the points written
//   OUT/README.md      what was rendered, how, and every model's attribution (name, creator,
//                      catalogue, licence, licence file): CC-BY models must keep it
// The second-level folder is the object, so objects-held-out folds hold out whole models.
//
// Viewpoints: around the model's bounding-box centre, azimuth uniform, elevation and distance
// from a ViewpointRange. Table-top objects use `table_top` (a Kinect's 0.6-1.5 m); furniture
// uses `furniture`'s elevations at the distances where the model's bounding sphere fits the
// frame's narrower field of view (times fit_margin) up to furniture_distance_spread times that.
// A table-top model too large for its range at 0.6 m is moved back the same way. A view with
// fewer than min_view_points points (an object seen edge-on, a flat one from the side) is
// replaced by the next viewpoint of the model's sequence.
//
// Determinism: a model's viewpoints and noise seeds come from (seed, catalogue, model id) only,
// so the same (categories, views, seed) gives the same bytes whatever the thread count and
// whatever other categories are rendered beside it.
//
// Threading: RenderCatalogue renders models in parallel (params.threads; 0 = every core); the
// progress callback is called from one thread at a time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "oe3d/camera/depth_camera.h"
#include "oe3d/io/furniture_catalog.h"

namespace oe3d::camera {

struct CatalogueRenderParams {
    std::vector<std::string> categories;      // empty: every category of the chosen size class
    std::optional<io::SizeClass> size_class;  // nullopt: both
    int views_per_model = 0;     // V for every model, or 0 to derive it from views_per_category
    int views_per_category = 0;  // V = ceil(views_per_category / models) per category
    int min_models = 3;          // categories with fewer models are left out (an error if named)
    std::uint64_t seed = 1;
    int threads = 0;  // 0 = every core

    RenderParams render;       // intrinsics, noise, colour
    ViewpointRange table_top;  // the defaults: elevation 15-75 degrees, 0.6-1.5 m
    ViewpointRange furniture{10.0, 45.0, 0.6, 1.5};  // only its elevations are read
    double fit_margin = 1.05;                        // bounding sphere to frame
    double furniture_distance_spread = 1.25;         // furniture distances: fit .. fit * spread
    int min_view_points = 100;
    // Point budget per view: keep a seeded random subset of at most max_points (0 = all).
    int max_points = 10000;
    // `out` may be an earlier render (a folder holding manifest.tsv): it is replaced once the
    // new render is complete. Any other non-empty folder is still refused.
    bool replace = false;

    // InvalidArgument naming the field.
    void Validate() const;
};

// The models chosen for a render: the table's rows after the size class, the category list
// and min_models, grouped by category (categories in natural order, models in table order).
struct CatalogueSelection {
    struct Category {
        std::string name;
        io::SizeClass size_class = io::SizeClass::kTableTop;
        std::vector<io::CatalogueEntry> models;
        int views_per_model = 0;
    };
    std::vector<Category> categories;
    std::vector<std::string> left_out;  // categories with fewer than min_models models

    std::size_t models() const;
    std::size_t views() const;
};

// InvalidArgument for a named category the table lacks (or of the other size class, or with
// fewer than min_models models), for no category left, or for neither views_per_model nor
// views_per_category set.
CatalogueSelection SelectCatalogue(const std::vector<io::CatalogueEntry>& table,
                                   const CatalogueRenderParams& params);

// The range a model's viewpoints come from (see Viewpoints above); `placed` is the model's
// mesh as PlaceFurniture returns it.
ViewpointRange ModelViewpointRange(const io::TriangleMesh& placed, io::SizeClass size_class,
                                   const CatalogueRenderParams& params);

struct CatalogueRenderProgress {
    std::size_t done = 0;  // models finished
    std::size_t total = 0;
    std::string object;     // e.g. "chair/chair_3"
    std::size_t views = 0;  // views written so far
    double seconds = 0.0;   // since the start
};
using CatalogueProgress = std::function<void(const CatalogueRenderProgress&)>;

struct CatalogueRenderSummary {
    std::size_t categories = 0;
    std::size_t objects = 0;
    std::size_t views = 0;
    std::size_t points = 0;          // over every view
    std::size_t replaced_views = 0;  // viewpoints skipped for too few points
    double seconds = 0.0;
};

// Whether RenderCatalogue may write `out`: true when it is an earlier render to replace (with
// `replace`), false when it does not exist or is an empty folder; IoError otherwise (a file, a
// folder that is not empty, one that is not a render even with `replace`).
bool CheckRenderOutput(const std::filesystem::path& out, bool replace);

// Renders `selection` into `out`, which must not exist or be an empty folder (or, with
// params.replace, an earlier render). The set is
// written into a sibling folder and renamed to `out` when complete: an error (a model that
// does not load, a write that fails) leaves `out` as it was. `command_line` is recorded in
// README.md. Errors: IoError for `out` not empty or not writable and for a missing catalogue,
// FormatError for an unreadable model (naming the archive and the model), InvalidInput for a
// model that gives fewer than min_view_points points from every viewpoint tried.
CatalogueRenderSummary RenderCatalogue(const CatalogueSelection& selection,
                                       const std::filesystem::path& furniture_dir,
                                       const std::filesystem::path& out,
                                       const CatalogueRenderParams& params,
                                       const std::string& command_line = "",
                                       const CatalogueProgress& progress = {});

}  // namespace oe3d::camera
