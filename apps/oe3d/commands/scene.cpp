// `oe3d scene ...`: table-top scenes (Kasaei IROS 2019, section V-C).
//
//   oe3d scene segment SCENE --out DIR [--json] [--image OUT.png]
//       one PCD per object (DIR/object_<i>.pcd) and a summary of each object
//   oe3d scene recognize MEMORY SCENE [--json] [--image OUT.png] [--unknown-threshold T]
//       every object's category (or unknown) and distance
//   oe3d scene teach MEMORY SCENE --labels "0=mug,320x240=bowl" [--json] [--image OUT.png]
//       teaches the named objects of the scene to the memory
//   oe3d scene evaluate SCENE... [--json]
//       segmentation quality against the scenes' labels (mOSD: label / 10 = object)
//
// Objects are numbered largest first, the same way by every sub-command (same parameters,
// same seed), so the indices `segment` prints are the ones `teach --labels` takes.
#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "agent_options.h"
#include "command.h"
#include "drawing_commands.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/evaluation/progress.h"
#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/io/pcd.h"
#include "oe3d/memory/memory.h"
#include "oe3d/scene/evaluation.h"
#include "oe3d/scene/recognition.h"
#include "oe3d/scene/render.h"
#include "oe3d/scene/segmentation.h"
#include "scene_options.h"

namespace oe3d::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Options {
    std::string memory;
    std::vector<std::string> scenes;
    std::string out;
    std::string image;
    std::string labels;
    bool json = false;
    double unknown_threshold = 0.0;
    double min_iou = 0.5;
    int threads = 1;
    bool create = false;
    std::string method;
    AgentOptions agent;  // with teach --create: the new memory's parameters
    std::string pool;
    SegmentationOptions segmentation_options;  // as given
    scene::SegmentationParams segmentation;    // resolved by Prepare
};

void Prepare(Options& options) {
    options.segmentation = options.segmentation_options.Resolve();
    if (options.threads < 0 || options.threads > 1024) {
        throw InvalidArgument("--threads " + std::to_string(options.threads) +
                              ": must be in 0..1024");
    }
}

struct LoadedScene {
    std::string path;
    io::PointCloud cloud;
    scene::Segmentation segmentation;
};

LoadedScene Segment(const std::string& path, const Options& options) {
    LoadedScene loaded{path, io::LoadCloud(path), {}};
    try {
        loaded.segmentation = scene::SegmentTableTop(loaded.cloud, options.segmentation);
    } catch (const InvalidInput& error) {
        throw InvalidInput(path + ": " + error.what());
    }
    return loaded;
}

json Vec(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }

std::string BoxText(const std::optional<scene::ImageBox>& box) {
    if (!box) return "-";
    return std::to_string(box->col_min) + "," + std::to_string(box->row_min) + "-" +
           std::to_string(box->col_max) + "," + std::to_string(box->row_max);
}

json ObjectJson(const scene::SegmentedObject& object, std::size_t index) {
    json j = {{"index", index},
              {"points", object.indices.size()},
              {"centroid", Vec(object.centroid)},
              {"size", Vec(object.max - object.min)},
              {"height", object.height}};
    if (object.box) {
        j["box"] = {object.box->col_min, object.box->row_min, object.box->col_max,
                    object.box->row_max};
    } else {
        j["box"] = nullptr;
    }
    return j;
}

json SceneJson(const LoadedScene& loaded) {
    const auto& s = loaded.segmentation;
    return {{"scene", loaded.path},
            {"points", loaded.cloud.size()},
            {"organized", loaded.cloud.organized()},
            {"width", loaded.cloud.width},
            {"height", loaded.cloud.height},
            {"plane", {{"normal", Vec(s.plane.normal)}, {"d", s.plane.d}}},
            {"table_points", s.table_indices.size()}};
}

void PrintSceneLine(const LoadedScene& loaded) {
    const auto& s = loaded.segmentation;
    std::printf("%s: %zu points%s, table n=(%.3f, %.3f, %.3f) d=%.3f (%zu points), %zu objects\n",
                loaded.path.c_str(), loaded.cloud.size(),
                loaded.cloud.organized() ? (", organized " + std::to_string(loaded.cloud.width) +
                                            "x" + std::to_string(loaded.cloud.height))
                                               .c_str()
                                         : "",
                s.plane.normal.x(), s.plane.normal.y(), s.plane.normal.z(), s.plane.d,
                s.table_indices.size(), s.objects.size());
}

void PrintJson(const json& j) { std::printf("%s\n", j.dump(2).c_str()); }

int RunSegment(Options& options) {
    Prepare(options);
    const LoadedScene loaded = Segment(options.scenes.at(0), options);
    const fs::path out = options.out;
    std::error_code error;
    fs::create_directories(out, error);
    if (error) throw IoError(out.string() + ": cannot create folder: " + error.message());
    json objects = json::array();
    const auto& segmentation = loaded.segmentation;
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        const fs::path file = out / ("object_" + std::to_string(o) + ".pcd");
        io::SavePcd(file, segmentation.objects[o].cloud);
        json j = ObjectJson(segmentation.objects[o], o);
        j["file"] = file.string();
        objects.push_back(std::move(j));
    }
    if (!options.image.empty()) scene::RenderScene(loaded.cloud, segmentation, {}, options.image);
    if (options.json) {
        json j = SceneJson(loaded);
        j["objects"] = std::move(objects);
        PrintJson(j);
        return 0;
    }
    PrintSceneLine(loaded);
    std::printf("%-6s %7s %25s %22s %7s  %-17s %s\n", "object", "points", "centroid (m)",
                "size (m)", "height", "image box", "file");
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        const auto& object = segmentation.objects[o];
        const Eigen::Vector3f size = object.max - object.min;
        std::printf("%-6zu %7zu %8.3f %8.3f %8.3f %6.3f %6.3f %6.3f %7.3f  %-17s %s\n", o,
                    object.indices.size(), object.centroid.x(), object.centroid.y(),
                    object.centroid.z(), size.x(), size.y(), size.z(), object.height,
                    BoxText(object.box).c_str(), objects[o]["file"].get<std::string>().c_str());
    }
    return 0;
}

int RunRecognize(Options& options) {
    Prepare(options);
    auto memory = memory::Memory::Open(options.memory, memory::Mode::kRead);
    const LoadedScene loaded = Segment(options.scenes.at(0), options);
    const auto& segmentation = loaded.segmentation;
    const auto views =
        scene::ObjectFeatures(segmentation, memory.params().Extraction(), options.threads);
    const learning::Agent& agent = memory.agent();
    const scene::UnknownRule rule(agent, options.unknown_threshold);
    json objects = json::array();
    std::vector<scene::ObjectLabel> labels;
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        learning::Recognition recognition;
        if (views[o].keypoints.rows() > 0) recognition = rule.Apply(memory.Recognize(views[o]));
        json j = ObjectJson(segmentation.objects[o], o);
        j["category"] = recognition.category;
        j["distance"] = recognition.ranking.empty() ? json(nullptr) : json(recognition.distance);
        if (rule.threshold() > 0.0) j["normalised_distance"] = rule.Normalised(recognition);
        if (!recognition.ranking.empty()) j["nearest"] = recognition.ranking.front().category;
        objects.push_back(std::move(j));
        char text[160];
        if (recognition.ranking.empty()) {
            std::snprintf(text, sizeof text, "%zu %s", o, recognition.category.c_str());
        } else {
            std::snprintf(text, sizeof text, "%zu %s %.3f", o, recognition.category.c_str(),
                          recognition.distance);
        }
        labels.push_back({text, recognition.category == learning::kUnknown});
    }
    if (!options.image.empty()) {
        scene::RenderScene(loaded.cloud, segmentation, labels, options.image);
    }
    if (options.json) {
        json j = SceneJson(loaded);
        j["memory"] = options.memory;
        j["unknown_threshold"] =
            rule.threshold() > 0.0 ? rule.threshold() : agent.params().unknown_threshold;
        j["objects"] = std::move(objects);
        PrintJson(j);
        return 0;
    }
    PrintSceneLine(loaded);
    std::printf("%-6s %-16s %9s %10s %-16s %7s  %s\n", "object", "category", "distance",
                "normalised", "nearest", "points", "image box");
    for (const auto& j : objects) {
        const std::string distance =
            j["distance"].is_null() ? "-" : std::to_string(j["distance"].get<double>());
        const std::string normalised = j.contains("normalised_distance")
                                           ? std::to_string(j["normalised_distance"].get<double>())
                                           : "-";
        const std::optional<scene::ImageBox> box =
            segmentation.objects[j["index"].get<std::size_t>()].box;
        std::printf("%-6zu %-16s %9.9s %10.10s %-16s %7zu  %s\n", j["index"].get<std::size_t>(),
                    j["category"].get<std::string>().c_str(), distance.c_str(), normalised.c_str(),
                    j.value("nearest", std::string("-")).c_str(), j["points"].get<std::size_t>(),
                    BoxText(box).c_str());
    }
    return 0;
}

// The parameters of a new memory for `teach --create`: the agent's defaults, --method, the
// agent parameter options and --seed.
learning::AgentParams CreateParams(const Options& options) {
    learning::AgentParams params = options.agent.Params();
    if (!options.method.empty()) params.method.method = options.method;
    params.method.seed = options.segmentation.seed;
    params.Validate();
    params.RejectIgnored(options.agent.Given());
    return params;
}

// The shared dictionary's pool: the views of --pool (a dataset folder or a view list), else
// every object of the teaching scene (the system starts knowing nothing).
FeatureMatrix CreatePool(const Options& options, const learning::AgentParams& params,
                         const std::vector<features::ViewFeatures>& scene_views) {
    if (options.pool.empty()) return representation::StackPool(scene_views);
    const io::Dataset dataset = fs::is_directory(options.pool) ? io::LoadDataset(options.pool)
                                                               : io::LoadViewList(options.pool);
    std::vector<features::ViewFeatures> views(dataset.views.size());
    features::FeatureParams one = params.Extraction();
    one.threads = 1;
    ParallelForDynamic(views.size(), options.threads, [&](std::size_t v) {
        try {
            views[v] = features::ExtractFeatures(io::LoadCloud(dataset.views[v].path), one);
        } catch (const InvalidInput& error) {
            throw InvalidInput(dataset.views[v].path.string() + ": " + error.what());
        }
    });
    return representation::StackPool(views);
}

int RunTeach(Options& options) {
    Prepare(options);
    if (!options.create &&
        (!options.method.empty() || !options.agent.Empty() || !options.pool.empty())) {
        throw InvalidArgument("--method, --pool and the agent parameters need --create");
    }
    // A new memory's parameters are checked before any work.
    std::optional<learning::AgentParams> create;
    if (options.create && !fs::exists(options.memory)) create = CreateParams(options);
    const LoadedScene loaded = Segment(options.scenes.at(0), options);
    const auto& segmentation = loaded.segmentation;
    const auto named = scene::ResolveLabels(options.labels, segmentation);
    std::optional<memory::Memory> memory;
    std::vector<features::ViewFeatures> views;
    if (create) {
        const learning::AgentParams& params = *create;
        views = scene::ObjectFeatures(segmentation, params.Extraction(), options.threads);
        const std::string source =
            options.pool.empty() ? options.scenes.at(0) + " (its objects)" : options.pool;
        memory.emplace(memory::Memory::Create(options.memory, params,
                                              CreatePool(options, params, views), source));
    } else {
        memory.emplace(memory::Memory::Open(options.memory, memory::Mode::kWrite));
        views = scene::ObjectFeatures(segmentation, memory->params().Extraction(), options.threads);
    }
    // One Teach per category, the objects in index order.
    std::map<std::string, std::vector<int>> by_category;
    for (const auto& [object, category] : named) {
        if (views[static_cast<std::size_t>(object)].keypoints.rows() == 0) {
            throw InvalidInput(loaded.path + ": object " + std::to_string(object) +
                               " has too few points to teach");
        }
        by_category[category].push_back(object);
    }
    json taught = json::array();
    for (const auto& [category, objects] : by_category) {
        std::vector<features::ViewFeatures> category_views;
        std::vector<std::string> sources;
        for (int o : objects) {
            category_views.push_back(views[static_cast<std::size_t>(o)]);
            sources.push_back(loaded.path + "#" + std::to_string(o));
        }
        const auto result = memory->Teach(category, category_views, sources);
        taught.push_back({{"category", category},
                          {"objects", objects},
                          {"created", result.created},
                          {"instances", result.category_instances}});
    }
    if (!options.image.empty()) {
        std::vector<scene::ObjectLabel> labels;
        for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
            const auto it = named.find(static_cast<int>(o));
            labels.push_back(it == named.end()
                                 ? scene::ObjectLabel{std::to_string(o), true}
                                 : scene::ObjectLabel{std::to_string(o) + " " + it->second, false});
        }
        scene::RenderScene(loaded.cloud, segmentation, labels, options.image);
    }
    if (options.json) {
        json j = SceneJson(loaded);
        j["memory"] = options.memory;
        j["taught"] = std::move(taught);
        json objects = json::array();
        for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
            objects.push_back(ObjectJson(segmentation.objects[o], o));
        }
        j["objects"] = std::move(objects);
        PrintJson(j);
        return 0;
    }
    PrintSceneLine(loaded);
    for (const auto& t : taught) {
        std::string list;
        for (int o : t["objects"]) list += (list.empty() ? "" : ",") + std::to_string(o);
        std::printf("taught object%s %s as %s (%s category, %d instances)\n",
                    t["objects"].size() > 1 ? "s" : "", list.c_str(),
                    t["category"].get<std::string>().c_str(),
                    t["created"].get<bool>() ? "new" : "existing", t["instances"].get<int>());
    }
    return 0;
}

// Sums of per-scene counts; precision and recall over many scenes.
struct ScoreSums {
    int labelled = 0;
    int segmented = 0;
    int judged = 0;
    int recovered = 0;
    int matched = 0;

    void Add(const scene::SegmentationScore& score) {
        labelled += score.labelled;
        segmented += score.segmented;
        judged += score.judged;
        recovered += score.recovered;
        matched += score.matched;
    }
    double Precision() const { return judged > 0 ? static_cast<double>(matched) / judged : 1.0; }
    double Recall() const { return labelled > 0 ? static_cast<double>(recovered) / labelled : 1.0; }
    json Json() const {
        return {{"labelled", labelled}, {"segments", segmented},    {"recovered", recovered},
                {"matched", matched},   {"precision", Precision()}, {"recall", Recall()}};
    }
};

json ScoreJson(const scene::SegmentationScore& score) {
    json ious = json::array();
    for (const auto& object : score.objects) {
        ious.push_back({{"label", object.object},
                        {"points", object.points},
                        {"segment", object.segment},
                        {"iou", object.iou}});
    }
    return {{"labelled", score.labelled}, {"recovered", score.recovered},
            {"matched", score.matched},   {"precision", score.precision},
            {"recall", score.recall},     {"overlaps", std::move(ious)}};
}

json SegmentationParamsJson(const scene::SegmentationParams& p) {
    json j = {{"segmenter", scene::SegmenterName(p.segmenter)},
              {"up", Vec(p.up)},
              {"max_plane_angle_deg", p.max_plane_angle_deg},
              {"plane_distance", p.plane_distance},
              {"min_height", p.min_height},
              {"max_height", p.max_height},
              {"min_cluster_size", p.min_cluster_size},
              {"max_cluster_size", p.max_cluster_size},
              {"seed", p.seed}};
    if (p.segmenter == scene::Segmenter::kEuclidean) {
        j["cluster_tolerance"] = p.cluster_tolerance;
    } else {
        const auto& c = p.convex;
        j["convex"] = {{"voxel_resolution", c.voxel_resolution},
                       {"seed_resolution", c.seed_resolution},
                       {"spatial_importance", c.spatial_importance},
                       {"normal_importance", c.normal_importance},
                       {"colour_importance", c.colour_importance},
                       {"refinement_iterations", c.refinement_iterations},
                       {"concavity_tolerance_deg", c.concavity_tolerance_deg},
                       {"sanity_criterion", c.sanity_criterion},
                       {"step_criterion", c.step_criterion},
                       {"step_tolerance", c.step_tolerance},
                       {"colour_threshold", c.colour_threshold},
                       {"colour_flat_deg", c.colour_flat_deg},
                       {"min_segment_points", c.min_segment_points}};
    }
    return j;
}

// Every scene scored per part (each mOSD label >= 10) and per object (label / 10), summed per
// mOSD group (by file name) and over all scenes.
int RunEvaluate(Options& options) {
    Prepare(options);
    if (!(options.min_iou > 0.0 && options.min_iou <= 1.0)) {
        throw InvalidArgument("--min-iou must be in (0, 1]");
    }
    json rows = json::array();
    std::map<std::string, std::pair<ScoreSums, ScoreSums>> groups;  // part, object
    std::vector<std::string> group_order;
    std::pair<ScoreSums, ScoreSums> total;
    const auto line = [](const std::string& name, const std::string& group, int segments,
                         const ScoreSums& part, const ScoreSums& object) {
        std::printf("%-16s %-10s %5d %6d %5d %6.2f %6.2f %6d %5d %6.2f %6.2f\n", name.c_str(),
                    group.c_str(), segments, part.labelled, part.recovered, part.Precision(),
                    part.Recall(), object.labelled, object.recovered, object.Precision(),
                    object.Recall());
    };
    if (!options.json) {
        std::printf("%-16s %-10s %5s %6s %5s %6s %6s %6s %5s %6s %6s\n", "scene", "group", "segs",
                    "parts", "found", "P", "R", "objs", "found", "P", "R");
    }
    evaluation::ProgressCounter progress(ProgressLines("scene evaluate"), "scene",
                                         options.scenes.size());
    for (std::size_t index = 0; index < options.scenes.size(); ++index) {
        const std::string& path = options.scenes[index];
        LoadedScene loaded{path, io::LoadCloud(path), {}};
        const auto started = std::chrono::steady_clock::now();
        try {
            loaded.segmentation = scene::SegmentTableTop(loaded.cloud, options.segmentation);
        } catch (const InvalidInput& error) {
            throw InvalidInput(path + ": " + error.what());
        }
        const double milliseconds =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
                .count();
        scene::SegmentationScore part, object;
        try {
            part = scene::ScoreSegmentation(loaded.cloud, loaded.segmentation, options.min_iou, 1,
                                            scene::LabelUnit::kPart);
            object = scene::ScoreSegmentation(loaded.cloud, loaded.segmentation, options.min_iou, 1,
                                              scene::LabelUnit::kObject);
        } catch (const InvalidInput& error) {
            throw InvalidInput(path + ": " + error.what());
        }
        std::string group = scene::MosdGroup(path);
        if (group.empty()) group = "other";
        if (!groups.count(group)) group_order.push_back(group);
        auto& sums = groups[group];
        sums.first.Add(part);
        sums.second.Add(object);
        total.first.Add(part);
        total.second.Add(object);
        rows.push_back({{"scene", path},
                        {"group", group},
                        {"segments", loaded.segmentation.objects.size()},
                        {"segmentation_ms", milliseconds},
                        {"part", ScoreJson(part)},
                        {"object", ScoreJson(object)}});
        if (!options.json) {
            ScoreSums p, o;
            p.Add(part);
            o.Add(object);
            line(fs::path(path).stem().string(), group,
                 static_cast<int>(loaded.segmentation.objects.size()), p, o);
            std::fflush(stdout);
        }
        progress.Finished(index, part.recall);
    }
    if (options.json) {
        json by_group = json::object();
        for (const auto& [name, sums] : groups) {
            by_group[name] = {{"part", sums.first.Json()}, {"object", sums.second.Json()}};
        }
        PrintJson({{"min_iou", options.min_iou},
                   {"segmentation", SegmentationParamsJson(options.segmentation)},
                   {"scenes", std::move(rows)},
                   {"groups", std::move(by_group)},
                   {"total", {{"part", total.first.Json()}, {"object", total.second.Json()}}}});
    } else {
        for (const auto& name : group_order) {
            const auto& sums = groups[name];
            line(name, "", sums.first.segmented, sums.first, sums.second);
        }
        line("all", "", total.first.segmented, total.first, total.second);
    }
    return 0;
}

std::function<int()> Setup(CLI::App& app) {
    auto options = std::make_shared<Options>();
    app.require_subcommand(1);
    SetExample(app,
               "oe3d scene teach kitchen.oe3d scene.pcd --create --method hybrid "
               "--labels \"0=mug,2=bowl\"\n"
               "  oe3d scene recognize kitchen.oe3d scene.pcd --image scene.png --json");

    CLI::App* segment = app.add_subcommand("segment", "One PCD per object of a table-top scene");
    segment->add_option("SCENE", options->scenes, "Scene point cloud (.pcd or .ply)")
        ->required()
        ->expected(1);
    segment->add_option("--out", options->out, "Folder for object_<i>.pcd")->required();
    segment->add_flag("--json", options->json, "Summary as JSON");
    segment->add_option("--image", options->image, "PNG of the scene with the objects outlined");
    AddSegmentationOptions(*segment, options->segmentation_options);
    SetExample(*segment, "oe3d scene segment scene.pcd --out objects/ --image scene.png");

    CLI::App* recognize =
        app.add_subcommand("recognize", "The category (or unknown) of every object of a scene");
    recognize->add_option("MEMORY", options->memory, "Memory file")->required();
    recognize->add_option("SCENE", options->scenes, "Scene point cloud")->required()->expected(1);
    recognize->add_flag("--json", options->json, "Results as JSON");
    recognize->add_option("--image", options->image, "PNG with each object outlined and named");
    recognize
        ->add_option("--unknown-threshold", options->unknown_threshold,
                     "Answer unknown when the distance over the category's spread "
                     "exceeds this (0 = the memory's own setting)")
        ->capture_default_str();
    recognize->add_option("--threads", options->threads, "Threads (0 = all cores)")
        ->capture_default_str();
    AddSegmentationOptions(*recognize, options->segmentation_options);
    SetExample(*recognize,
               "oe3d scene recognize kitchen.oe3d scene.pcd --unknown-threshold 2 --json");

    CLI::App* teach = app.add_subcommand("teach", "Teach the named objects of a scene");
    teach->add_option("MEMORY", options->memory, "Memory file")->required();
    teach->add_option("SCENE", options->scenes, "Scene point cloud")->required()->expected(1);
    teach
        ->add_option("--labels", options->labels,
                     "Objects to teach: INDEX=CATEGORY or COLxROW=CATEGORY, comma-separated")
        ->required();
    teach->add_flag("--create", options->create,
                    "Create the memory when it does not exist (an empty agent)");
    teach->add_option("--method", options->method, "With --create: the method (default hybrid)");
    teach->add_option("--pool", options->pool,
                      "With --create: dataset folder or view list for the shared dictionary "
                      "(default: the scene's objects)");
    teach->add_flag("--json", options->json, "Results as JSON");
    teach->add_option("--image", options->image, "PNG with the taught objects named");
    teach->add_option("--threads", options->threads, "Threads (0 = all cores)")
        ->capture_default_str();
    AddSegmentationOptions(*teach, options->segmentation_options);
    // With --create: every other agent parameter, spelled as `oe3d init` spells it.
    options->agent.Add(*teach, AgentOptions::Fields::kAll, {"method", "seed", "threads"});
    SetExample(*teach,
               "oe3d scene teach kitchen.oe3d scene.pcd --labels \"0=mug,320x240=bowl\" --create "
               "--method hybrid --pool restaurant20 --specific-neighbours 3");

    CLI::App* evaluate = app.add_subcommand(
        "evaluate", "Segmentation precision and recall against labelled scenes (mOSD)");
    evaluate->add_option("SCENE", options->scenes, "Labelled scenes")->required();
    evaluate->add_flag("--json", options->json, "Results as JSON");
    evaluate->add_option("--min-iou", options->min_iou, "IoU for an object to count as found")
        ->capture_default_str();
    AddSegmentationOptions(*evaluate, options->segmentation_options);
    SetExample(*evaluate, "oe3d scene evaluate mosd_learn/learn*.pcd --min-iou 0.5 --json");

    return [options, segment, recognize, teach, evaluate]() {
        if (segment->parsed()) return RunSegment(*options);
        if (recognize->parsed()) return RunRecognize(*options);
        if (teach->parsed()) return RunTeach(*options);
        if (evaluate->parsed()) return RunEvaluate(*options);
        return 2;
    };
}

}  // namespace

OE3D_COMMAND(kSceneCommand.name, kSceneCommand.description, Setup);

}  // namespace oe3d::cli
