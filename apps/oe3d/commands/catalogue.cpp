// `oe3d catalogue list` and `oe3d catalogue render`: the categories of the catalogue table
// (catalogue/sweethome3d-furniture.tsv, Debian's Sweet Home 3D furniture sorted into object
// categories) and an object-view data set rendered from them by the virtual depth camera
// (camera/catalogue_render.h, docs/camera.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "drawing_commands.h"
#include "oe3d/camera/catalogue_render.h"
#include "oe3d/core/error.h"
#include "oe3d/core/text.h"
#include "oe3d/io/furniture_catalog.h"

namespace oe3d::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTableName = "sweethome3d-furniture.tsv";

// The table in the source tree, else installed beside the program (share/oe3d/catalogue).
fs::path DefaultTable() {
    const fs::path source = fs::path(OE3D_CATALOGUE_DIR) / kTableName;
    if (fs::is_regular_file(source)) return source;
    std::error_code error;
    const fs::path exe = fs::read_symlink("/proc/self/exe", error);
    if (!error) {
        const fs::path installed =
            exe.parent_path().parent_path() / "share" / "oe3d" / "catalogue" / kTableName;
        if (fs::is_regular_file(installed)) return installed;
    }
    return source;
}

std::optional<io::SizeClass> ParseSizeClassOption(const std::string& text) {
    if (text == "all") return std::nullopt;
    try {
        return io::ParseSizeClass(text);
    } catch (const InvalidArgument&) {
        throw InvalidArgument("--size-class: " + Quoted(text) +
                              " is not table-top, furniture or all");
    }
}

std::vector<std::string> SplitCommas(const std::string& text) {
    std::vector<std::string> parts;
    std::stringstream stream(text);
    std::string part;
    while (std::getline(stream, part, ',')) {
        if (part.empty()) throw InvalidArgument("--categories: an empty name in " + Quoted(text));
        parts.push_back(part);
    }
    return parts;
}

struct ListOptions {
    std::string table;
    std::string size_class = "all";
    int min_models = 1;
};

int RunList(const ListOptions& options) {
    const auto size_class = ParseSizeClassOption(options.size_class);
    if (options.min_models < 1) throw InvalidArgument("--min-models must be 1 or more");
    const fs::path table_path = options.table.empty() ? DefaultTable() : fs::path(options.table);
    const auto table = io::LoadCatalogueTable(table_path);
    std::map<std::string, std::pair<io::SizeClass, int>> categories;
    for (const auto& entry : table) {
        auto& [cls, models] = categories[entry.category];
        cls = entry.size_class;
        ++models;
    }
    std::vector<std::pair<std::string, std::pair<io::SizeClass, int>>> shown;
    for (const auto& item : categories) {
        if (size_class && item.second.first != *size_class) continue;
        if (item.second.second < options.min_models) continue;
        shown.push_back(item);
    }
    int models = 0, table_top = 0;
    std::size_t width = 8;
    for (const auto& [name, info] : shown) {
        models += info.second;
        table_top += info.first == io::SizeClass::kTableTop ? 1 : 0;
        width = std::max(width, name.size());
    }
    std::printf("%s: %zu categories (%d table-top, %zu furniture), %d models\n",
                table_path.string().c_str(), shown.size(), table_top,
                shown.size() - static_cast<std::size_t>(table_top), models);
    const int w = static_cast<int>(width);
    std::printf("%-*s  %-10s %6s\n", w, "category", "size class", "models");
    for (const auto& [name, info] : shown) {
        std::printf("%-*s  %-10s %6d\n", w, name.c_str(), io::SizeClassName(info.first).c_str(),
                    info.second);
    }
    return 0;
}

struct RenderOptions {
    std::string out;
    std::string categories;
    bool all = false;
    std::string size_class = "all";
    int views_per_model = 10;
    int views_per_category = 0;
    std::uint64_t seed = 1;
    int min_models = 3;
    std::string furniture_dir = io::kDefaultFurnitureDir;
    std::string table;
    int threads = 0;
    int max_points = 10000;
    bool no_noise = false;
    bool force = false;
};

// The command as it could be typed again, for the data set's README.
std::string CommandLine(const RenderOptions& o, const fs::path& table) {
    std::string line = "oe3d catalogue render --out " + o.out;
    line += o.all ? " --all" : " --categories " + o.categories;
    if (o.size_class != "all") line += " --size-class " + o.size_class;
    line += o.views_per_category > 0
                ? " --views-per-category " + std::to_string(o.views_per_category)
                : " --views-per-model " + std::to_string(o.views_per_model);
    line += " --seed " + std::to_string(o.seed) + " --min-models " + std::to_string(o.min_models) +
            " --max-points " + std::to_string(o.max_points) + " --furniture-dir " +
            o.furniture_dir + " --table " + table.string();
    if (o.no_noise) line += " --no-noise";
    return line;
}

int RunRender(const RenderOptions& options) {
    if (options.all == !options.categories.empty()) {
        throw InvalidArgument("name the categories to render (--categories a,b,...) or --all");
    }
    camera::CatalogueRenderParams params;
    params.size_class = ParseSizeClassOption(options.size_class);
    if (!options.all) params.categories = SplitCommas(options.categories);
    params.views_per_model = options.views_per_category > 0 ? 0 : options.views_per_model;
    params.views_per_category = options.views_per_category;
    if (options.views_per_category == 0 && options.views_per_model < 1) {
        throw InvalidArgument("--views-per-model must be 1 or more");
    }
    params.seed = options.seed;
    params.min_models = options.min_models;
    params.threads = options.threads;
    params.max_points = options.max_points;
    params.render.noise.enabled = !options.no_noise;
    params.replace = options.force;
    params.Validate();

    camera::CheckRenderOutput(options.out, options.force);
    const fs::path table_path = options.table.empty() ? DefaultTable() : fs::path(options.table);
    const auto table = io::LoadCatalogueTable(table_path);
    const camera::CatalogueSelection selection = camera::SelectCatalogue(table, params);
    for (const auto& name : selection.left_out) {
        Note("catalogue render: leaving out " + name + " (fewer than " +
             std::to_string(options.min_models) + " models)");
    }
    Note("catalogue render: " + std::to_string(selection.categories.size()) + " categories, " +
         std::to_string(selection.models()) + " objects, " + std::to_string(selection.views()) +
         " views into " + options.out);

    const auto progress = [](const camera::CatalogueRenderProgress& step) {
        const double left = step.done == 0 ? 0.0
                                           : step.seconds / static_cast<double>(step.done) *
                                                 static_cast<double>(step.total - step.done);
        Note("catalogue render: object " + std::to_string(step.done) + "/" +
             std::to_string(step.total) + " done (" + step.object + "), " +
             std::to_string(step.views) + " views, " + DurationText(step.seconds) +
             " elapsed, about " + DurationText(left) + " left");
    };
    const auto summary =
        camera::RenderCatalogue(selection, options.furniture_dir, options.out, params,
                                CommandLine(options, table_path), progress);
    std::printf(
        "%s: %zu categories, %zu objects, %zu views, %zu points (%.0f a view), %zu "
        "viewpoints replaced for too few points, %s\n",
        options.out.c_str(), summary.categories, summary.objects, summary.views, summary.points,
        summary.views ? static_cast<double>(summary.points) / static_cast<double>(summary.views)
                      : 0.0,
        summary.replaced_views, DurationText(summary.seconds).c_str());
    return 0;
}

std::function<int()> Setup(CLI::App& app) {
    app.require_subcommand(1);
    auto* list = app.add_subcommand("list", "The categories of the catalogue table");
    auto list_options = std::make_shared<ListOptions>();
    list->add_option("--table", list_options->table,
                     "The catalogue table (default: catalogue/sweethome3d-furniture.tsv)");
    list->add_option("--size-class", list_options->size_class, "table-top, furniture or all")
        ->capture_default_str();
    list->add_option("--min-models", list_options->min_models,
                     "Only categories with at least this many models")
        ->capture_default_str();
    SetExample(*list, "oe3d catalogue list --size-class table-top");

    auto* render = app.add_subcommand(
        "render", "Render an object-view data set from the catalogue's models (virtual Kinect)");
    auto o = std::make_shared<RenderOptions>();
    render->add_option("--out", o->out, "Output folder (must not exist or be empty)")->required();
    auto* categories =
        render->add_option("--categories", o->categories, "Categories to render: a,b,...");
    render->add_flag("--all", o->all, "Every category of the table (of the size class)")
        ->excludes(categories);
    render->add_option("--size-class", o->size_class, "table-top, furniture or all")
        ->capture_default_str();
    auto* per_model =
        render->add_option("--views-per-model", o->views_per_model, "Views of each model")
            ->capture_default_str();
    render
        ->add_option("--views-per-category", o->views_per_category,
                     "Instead of --views-per-model: ceil(N / models) views of each model")
        ->excludes(per_model);
    render
        ->add_option(
            "--seed", o->seed,
            "seed of every random choice: the viewpoints, the sensor noise and the point subsets")
        ->capture_default_str();
    render
        ->add_option("--min-models", o->min_models,
                     "Leave out categories with fewer models (an error for a named one)")
        ->capture_default_str();
    render
        ->add_option("--furniture-dir", o->furniture_dir,
                     "Folder of the .sh3f catalogues (Debian's sweethome3d-furniture)")
        ->capture_default_str();
    render->add_option("--table", o->table,
                       "The catalogue table (default: catalogue/sweethome3d-furniture.tsv)");
    render->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str();
    render
        ->add_option("--max-points", o->max_points,
                     "At most this many points a view: a seeded random subset (0 = all)")
        ->capture_default_str();
    render->add_flag("--no-noise", o->no_noise, "An ideal depth camera (no Kinect noise)");
    render->add_flag("--force", o->force,
                     "Replace an earlier render in --out (a folder holding manifest.tsv)");
    SetExample(*render,
               "oe3d catalogue render --out views --all --views-per-category 300 --seed 1");

    return [list, list_options, render, o]() {
        if (list->parsed()) return RunList(*list_options);
        if (render->parsed()) return RunRender(*o);
        return 2;
    };
}

}  // namespace

OE3D_COMMAND(kCatalogueCommand.name, kCatalogueCommand.description, Setup);

}  // namespace oe3d::cli
