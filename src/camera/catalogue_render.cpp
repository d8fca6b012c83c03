#include "oe3d/camera/catalogue_render.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/core/random.h"
#include "oe3d/core/text.h"
#include "oe3d/io/dataset.h"
#include "oe3d/io/pcd.h"

namespace oe3d::camera {

namespace fs = std::filesystem;

namespace {

// FNV-1a, 64 bits: a model's stream of random numbers from its name alone.
std::uint64_t StableHash(std::string_view text) {
    std::uint64_t hash = 0xcbf29ce484222325ull;
    for (const char c : text) {
        hash ^= static_cast<unsigned char>(c);
        hash *= 0x100000001b3ull;
    }
    return hash;
}

// Keeps a seeded random subset of at most `limit` points, in their order; every per-point
// array follows. The cloud is written unorganized.
void LimitPoints(io::PointCloud& cloud, int limit, std::uint64_t seed) {
    cloud.pixel.clear();
    const std::size_t n = cloud.points.size();
    if (limit > 0 && n > static_cast<std::size_t>(limit)) {
        std::vector<std::uint32_t> order(n);
        std::iota(order.begin(), order.end(), 0u);
        Rng rng(seed);
        // Partial Fisher-Yates: the first `limit` entries are a uniform subset.
        for (std::size_t i = 0; i < static_cast<std::size_t>(limit); ++i) {
            const std::size_t j = i + static_cast<std::size_t>(rng.Below(n - i));
            std::swap(order[i], order[j]);
        }
        order.resize(static_cast<std::size_t>(limit));
        std::sort(order.begin(), order.end());
        auto keep = [&order](auto& values) {
            if (values.empty()) return;
            std::remove_reference_t<decltype(values)> kept;
            kept.reserve(order.size());
            for (const auto i : order) kept.push_back(values[i]);
            values = std::move(kept);
        };
        keep(cloud.points);
        keep(cloud.normals);
        keep(cloud.colours);
        keep(cloud.labels);
        keep(cloud.image_coords);
    }
    cloud.width = static_cast<int>(cloud.points.size());
    cloud.height = 1;
}

std::string Vector3Text(const Eigen::Vector3d& v) {
    return NumberText(v.x()) + "\t" + NumberText(v.y()) + "\t" + NumberText(v.z());
}

// A Markdown table cell: no pipes or line breaks.
std::string Cell(std::string text) {
    for (char& c : text) {
        if (c == '|') c = '/';
        if (c == '\n' || c == '\r' || c == '\t') c = ' ';
    }
    return text;
}

bool HasEntries(const fs::path& dir) {
    std::error_code error;
    return fs::directory_iterator(dir, error) != fs::directory_iterator();
}

// What one model's render produced.
struct ModelResult {
    std::vector<std::string> manifest_lines;
    std::size_t points = 0;
    std::size_t replaced = 0;
};

struct Job {
    const CatalogueSelection::Category* category = nullptr;
    io::FurnitureModel model;
    std::string object;  // <category>_<k>
};

}  // namespace

void CatalogueRenderParams::Validate() const {
    if (views_per_model < 0) throw InvalidArgument("views_per_model must be 0 or more");
    if (views_per_category < 0) throw InvalidArgument("views_per_category must be 0 or more");
    if (views_per_model > 100000 || views_per_category > 10000000) {
        throw InvalidArgument("views_per_model or views_per_category is absurdly large");
    }
    if (min_models < 1) throw InvalidArgument("min_models must be 1 or more");
    if (threads < 0 || threads > 1024) throw InvalidArgument("threads must be in 0..1024");
    if (!(fit_margin >= 1.0 && fit_margin <= 10.0)) {
        throw InvalidArgument("fit_margin must be in [1, 10]");
    }
    if (!(furniture_distance_spread >= 1.0 && furniture_distance_spread <= 10.0)) {
        throw InvalidArgument("furniture_distance_spread must be in [1, 10]");
    }
    if (min_view_points < 1) throw InvalidArgument("min_view_points must be 1 or more");
    if (max_points < 0) throw InvalidArgument("max_points must be 0 (all) or more");
    if (max_points > 0 && max_points < min_view_points) {
        throw InvalidArgument("max_points must be at least min_view_points");
    }
    render.intrinsics.Validate();
    table_top.Validate();
    furniture.Validate();
}

std::size_t CatalogueSelection::models() const {
    std::size_t n = 0;
    for (const auto& category : categories) n += category.models.size();
    return n;
}

std::size_t CatalogueSelection::views() const {
    std::size_t n = 0;
    for (const auto& category : categories) {
        n += category.models.size() * static_cast<std::size_t>(category.views_per_model);
    }
    return n;
}

CatalogueSelection SelectCatalogue(const std::vector<io::CatalogueEntry>& table,
                                   const CatalogueRenderParams& params) {
    params.Validate();
    if (params.views_per_model == 0 && params.views_per_category == 0) {
        throw InvalidArgument("set views per model or views per category");
    }
    std::map<std::string, CatalogueSelection::Category> by_name;
    for (const auto& entry : table) {
        auto& category = by_name[entry.category];
        category.name = entry.category;
        category.size_class = entry.size_class;
        category.models.push_back(entry);
    }
    std::set<std::string> wanted(params.categories.begin(), params.categories.end());
    for (const auto& name : wanted) {
        const auto it = by_name.find(name);
        if (it == by_name.end()) {
            throw InvalidArgument("category " + Quoted(name) + " is not in the catalogue table");
        }
        if (params.size_class && it->second.size_class != *params.size_class) {
            throw InvalidArgument("category " + Quoted(name) + " is " +
                                  io::SizeClassName(it->second.size_class) + ", not " +
                                  io::SizeClassName(*params.size_class));
        }
        if (static_cast<int>(it->second.models.size()) < params.min_models) {
            throw InvalidArgument(
                "category " + Quoted(name) + " has " + std::to_string(it->second.models.size()) +
                " models, fewer than the minimum " + std::to_string(params.min_models));
        }
    }
    CatalogueSelection selection;
    for (auto& [name, category] : by_name) {
        if (!wanted.empty() && wanted.count(name) == 0) continue;
        if (params.size_class && category.size_class != *params.size_class) continue;
        const int models = static_cast<int>(category.models.size());
        if (models < params.min_models) {
            selection.left_out.push_back(name);
            continue;
        }
        category.views_per_model = params.views_per_model > 0
                                       ? params.views_per_model
                                       : (params.views_per_category + models - 1) / models;
        selection.categories.push_back(std::move(category));
    }
    std::sort(selection.categories.begin(), selection.categories.end(),
              [](const auto& a, const auto& b) { return io::NaturalLess(a.name, b.name); });
    if (selection.categories.empty()) {
        throw InvalidArgument("no category of the catalogue table is left to render");
    }
    return selection;
}

ViewpointRange ModelViewpointRange(const io::TriangleMesh& placed, io::SizeClass size_class,
                                   const CatalogueRenderParams& params) {
    const auto bounds = placed.Bounds();
    const double radius = 0.5 * (bounds[1] - bounds[0]).cast<double>().norm();
    const Intrinsics& k = params.render.intrinsics;
    const double half_width = std::min(k.cx, k.width - k.cx);
    const double half_height = std::min(k.cy, k.height - k.cy);
    const double half_fov = std::min(std::atan(half_width / k.fx), std::atan(half_height / k.fy));
    const double fit = params.fit_margin * radius / std::sin(half_fov);
    if (size_class == io::SizeClass::kTableTop) {
        ViewpointRange range = params.table_top;
        range.min_distance = std::max(range.min_distance, fit);
        range.max_distance =
            std::max(range.max_distance, range.min_distance * params.furniture_distance_spread);
        return range;
    }
    ViewpointRange range = params.furniture;
    range.min_distance = fit;
    range.max_distance = fit * params.furniture_distance_spread;
    return range;
}

bool CheckRenderOutput(const fs::path& out, bool replace) {
    std::error_code error;
    if (!fs::exists(out, error)) return false;
    if (!fs::is_directory(out, error)) throw IoError(out.string() + ": exists and is not a folder");
    if (!HasEntries(out)) return false;
    if (!replace)
        throw IoError(out.string() +
                      ": exists and is not empty (--force replaces an earlier render)");
    if (!fs::exists(out / "manifest.tsv", error)) {
        throw IoError(out.string() +
                      ": exists, is not empty and is not a catalogue render (no manifest.tsv)");
    }
    return true;
}

CatalogueRenderSummary RenderCatalogue(const CatalogueSelection& selection,
                                       const fs::path& furniture_dir, const fs::path& out,
                                       const CatalogueRenderParams& params,
                                       const std::string& command_line,
                                       const CatalogueProgress& progress) {
    params.Validate();
    const auto start = std::chrono::steady_clock::now();
    auto elapsed = [&start] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };

    std::error_code error;
    const bool out_exists = fs::exists(out, error);
    const bool replacing = CheckRenderOutput(out, params.replace);

    // Every model, resolved before anything is written.
    std::vector<io::CatalogueEntry> entries;
    for (const auto& category : selection.categories) {
        entries.insert(entries.end(), category.models.begin(), category.models.end());
    }
    const std::vector<io::FurnitureModel> models =
        io::ResolveCatalogueEntries(entries, furniture_dir);
    std::vector<Job> jobs;
    {
        std::size_t i = 0;
        for (const auto& category : selection.categories) {
            for (std::size_t k = 0; k < category.models.size(); ++k, ++i) {
                jobs.push_back({&category, models[i], category.name + "_" + std::to_string(k + 1)});
            }
        }
    }

    const fs::path absolute = fs::absolute(out).lexically_normal();
    const fs::path parent = absolute.parent_path();
    if (!fs::is_directory(parent, error)) {
        throw IoError(parent.string() + ": no such folder (the parent of the output)");
    }
    // A hidden sibling, so that the rename is within one file system.
    std::string temp_name = absolute.filename().string();
    temp_name.insert(0, 1, '.');
    temp_name.append(".partial-").append(std::to_string(::getpid()));
    const fs::path temp = parent / temp_name;
    fs::remove_all(temp, error);
    if (!fs::create_directory(temp, error)) {
        throw IoError(temp.string() + ": cannot create: " + error.message());
    }

    std::vector<ModelResult> results(jobs.size());
    try {
        std::mutex mutex;
        std::size_t done = 0;
        std::size_t views_done = 0;
        ParallelForDynamic(jobs.size(), params.threads, [&](std::size_t j) {
            const Job& job = jobs[j];
            const auto& category = *job.category;
            const io::FurnitureArchive archive(furniture_dir / (job.model.catalogue + ".sh3f"));
            io::TriangleMesh mesh = PlaceOnTable(
                io::PlaceFurniture(io::LoadFurnitureMesh(archive, job.model), job.model), 1.0);
            if (mesh.empty()) {
                throw InvalidInput(archive.path().string() + ":" + job.model.model_path +
                                   ": no faces");
            }
            const auto bounds = mesh.Bounds();
            const Eigen::Vector3d target = (0.5f * (bounds[0] + bounds[1])).cast<double>();
            const ViewpointRange range = ModelViewpointRange(mesh, category.size_class, params);
            const Rng model_rng =
                Rng(params.seed).Fork(StableHash(job.model.catalogue + "/" + job.model.id));
            const int wanted = category.views_per_model;
            const int attempts = wanted + std::max(8, wanted);
            const auto viewpoints =
                SampleViewpoints(range, target, attempts, model_rng.Fork(0).Next());
            const DepthCamera camera(mesh, params.render);

            const fs::path folder = temp / category.name / job.object;
            fs::create_directories(folder);
            ModelResult& result = results[j];
            int written = 0;
            for (int a = 0; a < attempts && written < wanted; ++a) {
                const std::uint64_t seed = model_rng.Fork(1 + static_cast<std::uint64_t>(a)).Next();
                io::PointCloud cloud = camera.Render(viewpoints[static_cast<std::size_t>(a)], seed);
                if (static_cast<int>(cloud.size()) < params.min_view_points) {
                    ++result.replaced;
                    continue;
                }
                LimitPoints(cloud, params.max_points, seed ^ 0x9e3779b97f4a7c15ull);
                ++written;
                const std::string name = job.object + "_" + std::to_string(written) + ".pcd";
                io::SavePcd(folder / name, cloud, io::PcdEncoding::kBinaryCompressed);
                const auto& viewpoint = viewpoints[static_cast<std::size_t>(a)];
                result.manifest_lines.push_back(
                    category.name + "/" + job.object + "/" + name + "\t" + job.model.catalogue +
                    "\t" + job.model.id + "\t" + category.name + "\t" +
                    io::SizeClassName(category.size_class) + "\t" + job.object + "\t" +
                    Vector3Text(viewpoint.eye) + "\t" + Vector3Text(viewpoint.target) + "\t" +
                    std::to_string(seed) + "\t" + std::to_string(cloud.size()));
                result.points += cloud.size();
            }
            if (written < wanted) {
                throw InvalidInput(archive.path().string() + ": model " + Quoted(job.model.id) +
                                   ": only " + std::to_string(written) + " of " +
                                   std::to_string(attempts) + " viewpoints gave " +
                                   std::to_string(params.min_view_points) + " points or more");
            }
            std::lock_guard<std::mutex> lock(mutex);
            ++done;
            views_done += static_cast<std::size_t>(written);
            if (progress) {
                progress(
                    {done, jobs.size(), category.name + "/" + job.object, views_done, elapsed()});
            }
        });

        // The manifest, in the order of the jobs.
        {
            std::ofstream manifest(temp / "manifest.tsv", std::ios::binary);
            manifest << "view\tcatalogue\tmodel\tcategory\tsize_class\tobject\teye_x\teye_y\teye_"
                        "z\ttarget_x"
                        "\ttarget_y\ttarget_z\tseed\tpoints\n";
            for (const auto& result : results) {
                for (const auto& line : result.manifest_lines) manifest << line << "\n";
            }
            manifest.close();
            if (!manifest) throw IoError((temp / "manifest.tsv").string() + ": write failed");
        }

        // The README, with every model's attribution.
        {
            std::ostringstream text;
            std::size_t views = 0;
            for (const auto& result : results) views += result.manifest_lines.size();
            text << "# Object views rendered from Sweet Home 3D furniture\n\n"
                 << selection.categories.size() << " categories, " << jobs.size()
                 << " objects (one CAD model each), " << views
                 << " views, rendered by oe3d's virtual depth camera from the models of "
                    "Debian's sweethome3d-furniture package, as sorted by oe3d's catalogue "
                    "table (docs/catalogue.md).\n\n";
            if (!command_line.empty()) text << "Command:\n\n    " << command_line << "\n\n";
            const Intrinsics& k = params.render.intrinsics;
            text << "Camera: " << k.width << " x " << k.height << ", fx " << NumberText(k.fx)
                 << ", fy " << NumberText(k.fy) << ", cx " << NumberText(k.cx) << ", cy "
                 << NumberText(k.cy) << "; seed " << params.seed << "; at most "
                 << params.max_points << " points a view (0: all).\n\n"
                 << "Layout: `<category>/<category>_<k>/<category>_<k>_<view>.pcd` (the second "
                    "folder is the object), `manifest.tsv` (each view's model, viewpoint, seed "
                    "and points).\n\n"
                 << "## Categories\n\n| category | size class | objects | views per object |\n"
                 << "|---|---|---|---|\n";
            for (const auto& category : selection.categories) {
                text << "| " << category.name << " | " << io::SizeClassName(category.size_class)
                     << " | " << category.models.size() << " | " << category.views_per_model
                     << " |\n";
            }
            text << "\n## Attribution\n\nEach object is a model of a Sweet Home 3D furniture "
                    "catalogue, used under its licence. Models under a Creative Commons "
                    "Attribution licence are by the creators named here; keep this list with "
                    "the views.\n\n"
                 << "| object | model | name | creator | catalogue | licence | licence file in "
                    "the catalogue |\n|---|---|---|---|---|---|---|\n";
            for (const auto& job : jobs) {
                text << "| " << job.category->name << "/" << job.object << " | "
                     << Cell(job.model.id) << " | " << Cell(job.model.name) << " | "
                     << Cell(job.model.creator) << " | " << Cell(job.model.catalogue) << ".sh3f | "
                     << Cell(job.model.licence) << " | "
                     << Cell(job.model.licence_file.empty() ? "-" : job.model.licence_file)
                     << " |\n";
            }
            std::ofstream readme(temp / "README.md", std::ios::binary);
            readme << text.str();
            readme.close();
            if (!readme) throw IoError((temp / "README.md").string() + ": write failed");
        }

        // Complete: it takes the place of `out`.
        if (replacing) {
            fs::remove_all(out);
        } else if (out_exists) {
            fs::remove(out);
        }
        fs::rename(temp, absolute);
    } catch (const fs::filesystem_error& failure) {
        fs::remove_all(temp, error);
        throw IoError(failure.path1().string() + ": " + failure.code().message());
    } catch (...) {
        fs::remove_all(temp, error);
        throw;
    }

    CatalogueRenderSummary summary;
    summary.categories = selection.categories.size();
    summary.objects = jobs.size();
    for (const auto& result : results) {
        summary.views += result.manifest_lines.size();
        summary.points += result.points;
        summary.replaced_views += result.replaced;
    }
    summary.seconds = elapsed();
    return summary;
}

}  // namespace oe3d::camera
