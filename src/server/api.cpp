#include "oe3d/server/api.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <list>
#include <mutex>
#include <new>
#include <optional>
#include <span>
#include <string_view>
#include <system_error>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/memory/memory.h"
#include "oe3d/representation/method.h"
#include "oe3d/scene/recognition.h"
#include "scene_image.h"

namespace oe3d::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

// Errors with a status of their own (everything else maps by the oe3d error class).
struct HttpError : Error {
    HttpError(int status_code, const std::string& message) : Error(message), status(status_code) {}
    int status;
};

double Milliseconds(Clock::time_point since) {
    return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

// One line, whatever an exception's text holds.
std::string OneLine(std::string text) {
    for (char& c : text) {
        if (c == '\n' || c == '\r') c = ' ';
    }
    if (text.size() > 1000) text = text.substr(0, 1000) + "...";
    return text;
}

Response JsonResponse(int status, const json& body) {
    // Names come from files and clients: replace invalid UTF-8 rather than throw.
    return {status, "application/json", body.dump(-1, ' ', false, json::error_handler_t::replace)};
}

Response ErrorResponse(int status, const std::string& message) {
    return JsonResponse(status, {{"error", OneLine(message)}});
}

json Vec(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }

// "learn2.pcd" before "learn10.pcd": digits compare as numbers.
bool NaturalLess(const std::string& a, const std::string& b) {
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
        const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
        if (da && db) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
            while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
            std::string_view na(a.data() + i, ie - i), nb(b.data() + j, je - j);
            while (na.size() > 1 && na.front() == '0') na.remove_prefix(1);
            while (nb.size() > 1 && nb.front() == '0') nb.remove_prefix(1);
            if (na.size() != nb.size()) return na.size() < nb.size();
            if (na != nb) return na < nb;
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i;
            ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

// A segmented scene with its objects' features and pictures: immutable once made.
struct LoadedScene {
    std::string name;
    std::string source;  // "folder" or "upload"
    std::shared_ptr<const io::PointCloud> cloud;
    scene::Segmentation segmentation;
    std::vector<features::ViewFeatures> views;  // per object; empty features: too small
    SceneImage image;
    std::string png;
    json objects;  // per object: everything but the answers
    double segmentation_ms = 0.0;
    double features_ms = 0.0;
};

}  // namespace

void ServerParams::Validate() const {
    segmentation.Validate();
    limits.Validate();
    if (!(unknown_threshold >= 0.0) || !std::isfinite(unknown_threshold)) {
        throw InvalidArgument("unknown threshold: must be a finite number >= 0");
    }
    if (max_uploads > 10000) throw InvalidArgument("max uploads: must be in 0..10000");
    if (max_cached_scenes == 0) throw InvalidArgument("max cached scenes: must be > 0");
    if (max_view_points == 0) throw InvalidArgument("max view points: must be > 0");
    if (threads < 0 || threads > 1024) throw InvalidArgument("threads: must be in 0..1024");
    if (memory_timeout.count() < 0) throw InvalidArgument("memory timeout: must be >= 0");
    if (create) create->Validate();
}

struct Api::State {
    ServerParams params;
    features::FeatureParams extraction;  // of the memory (or the one it will be created with)

    // The memory: used under memory_mutex only.
    std::timed_mutex memory_mutex;
    std::optional<memory::Memory> memory;
    std::optional<scene::UnknownRule> rule;  // for the memory's state as of rule_generation
    bool rule_stale = true;

    // Scenes: under scenes_mutex.
    std::mutex scenes_mutex;
    std::map<std::string, std::shared_ptr<const io::PointCloud>> uploads;
    std::list<std::shared_ptr<const LoadedScene>> cache;  // most recently used first

    // ---- scenes ----

    std::vector<std::string> FolderScenes() const {
        std::vector<std::string> names;
        if (params.scenes.empty()) return names;
        std::error_code error;
        for (fs::directory_iterator it(params.scenes, error), end; !error && it != end;
             it.increment(error)) {
            std::error_code type_error;
            if (!it->is_regular_file(type_error)) continue;
            const std::string name = it->path().filename().string();
            try {
                CheckSceneName(name, params.limits);
            } catch (const InvalidArgument&) {
                continue;  // a name the API could not address (spaces, other extensions)
            }
            names.push_back(name);
        }
        std::sort(names.begin(), names.end(), NaturalLess);
        return names;
    }

    std::shared_ptr<const LoadedScene> Cached(const std::string& name) {
        std::lock_guard lock(scenes_mutex);
        for (auto it = cache.begin(); it != cache.end(); ++it) {
            if ((*it)->name == name) {
                auto found = *it;
                cache.splice(cache.begin(), cache, it);
                return found;
            }
        }
        return nullptr;
    }

    void Remember(std::shared_ptr<const LoadedScene> loaded) {
        std::lock_guard lock(scenes_mutex);
        for (auto it = cache.begin(); it != cache.end(); ++it) {
            if ((*it)->name == loaded->name) {
                cache.erase(it);
                break;
            }
        }
        cache.push_front(std::move(loaded));
        while (cache.size() > params.max_cached_scenes) cache.pop_back();
    }

    // Segments `cloud` and extracts its objects' features (no lock held: this is the slow
    // part). InvalidInput "scene NAME: ..." for a scene without a table.
    std::shared_ptr<const LoadedScene> Prepare(const std::string& name, const std::string& source,
                                               std::shared_ptr<const io::PointCloud> cloud) const {
        auto loaded = std::make_shared<LoadedScene>();
        loaded->name = name;
        loaded->source = source;
        loaded->cloud = std::move(cloud);
        const auto started = Clock::now();
        try {
            loaded->segmentation = scene::SegmentTableTop(*loaded->cloud, params.segmentation);
        } catch (const InvalidInput& error) {
            throw InvalidInput("scene " + name + ": " + error.what());
        }
        loaded->segmentation_ms = Milliseconds(started);
        const auto features_started = Clock::now();
        loaded->views = scene::ObjectFeatures(loaded->segmentation, extraction, params.threads);
        loaded->features_ms = Milliseconds(features_started);
        loaded->image = MakeSceneImage(*loaded->cloud, loaded->segmentation);
        loaded->png = EncodePng(loaded->image);
        const auto runs = ObjectRuns(loaded->image, loaded->segmentation.objects.size());
        loaded->objects = json::array();
        for (std::size_t o = 0; o < loaded->segmentation.objects.size(); ++o) {
            const auto& object = loaded->segmentation.objects[o];
            json mask = json::array();
            int col_min = loaded->image.width, row_min = loaded->image.height;
            int col_max = -1, row_max = -1;
            for (const PixelRun& run : runs[o]) {
                mask.push_back({run.row, run.col_min, run.col_max});
                col_min = std::min(col_min, run.col_min);
                col_max = std::max(col_max, run.col_max);
                row_min = std::min(row_min, run.row);
                row_max = std::max(row_max, run.row);
            }
            loaded->objects.push_back(
                {{"index", o},
                 {"points", object.indices.size()},
                 {"centroid", Vec(object.centroid)},
                 {"size", Vec(object.max - object.min)},
                 {"height", object.height},
                 {"teachable", loaded->views[o].keypoints.rows() > 0},
                 {"box",
                  col_max >= 0 ? json::array({col_min, row_min, col_max, row_max}) : json(nullptr)},
                 {"mask", std::move(mask)}});
        }
        return loaded;
    }

    std::shared_ptr<const LoadedScene> Scene(const std::string& raw_name) {
        const std::string name = CheckSceneName(raw_name, params.limits);
        if (auto found = Cached(name)) return found;
        std::shared_ptr<const io::PointCloud> cloud;
        std::string source;
        {
            std::lock_guard lock(scenes_mutex);
            const auto it = uploads.find(name);
            if (it != uploads.end()) {
                cloud = it->second;
                source = "upload";
            }
        }
        if (!cloud) {
            const auto names = FolderScenes();
            if (std::find(names.begin(), names.end(), name) == names.end()) {
                throw HttpError(404, "scene " + name + ": no such scene");
            }
            source = "folder";
            io::PointCloud read;
            try {
                read = io::LoadCloud(params.scenes / name);
            } catch (const Error& error) {
                throw InvalidInput("scene " + name + ": " + error.what());
            }
            if (read.size() > params.limits.max_points) {
                throw InvalidInput("scene " + name + ": " + std::to_string(read.size()) +
                                   " points, more than the limit of " +
                                   std::to_string(params.limits.max_points));
            }
            cloud = std::make_shared<const io::PointCloud>(std::move(read));
        }
        auto loaded = Prepare(name, source, std::move(cloud));
        Remember(loaded);
        return loaded;
    }

    // ---- memory (callers hold memory_mutex) ----

    std::unique_lock<std::timed_mutex> LockMemory() {
        std::unique_lock lock(memory_mutex, std::defer_lock);
        if (!lock.try_lock_for(params.memory_timeout)) {
            throw BusyError("busy: another request is using the memory (waited " +
                            std::to_string(params.memory_timeout.count()) + " ms)");
        }
        return lock;
    }

    // Opens the memory when it has appeared since (created by another process).
    void OpenIfCreated() {
        if (memory || !fs::exists(params.memory)) return;
        memory.emplace(
            memory::Memory::Open(params.memory, memory::Mode::kWrite, params.memory_timeout));
        CheckExtraction();
        rule_stale = true;
    }

    // The features the cached scenes hold must be the memory's.
    void CheckExtraction() {
        const features::FeatureParams actual = memory->params().Extraction();
        if (actual.Key() != extraction.Key()) {
            std::lock_guard lock(scenes_mutex);
            extraction = actual;
            cache.clear();
            throw BusyError(
                "busy: the memory was created by another process with other feature "
                "parameters; scenes are being re-read, try again");
        }
    }

    double EffectiveThreshold() {
        if (params.unknown_threshold > 0.0) return params.unknown_threshold;
        return memory ? memory->params().unknown_threshold
                      : (params.create ? params.create->unknown_threshold : 0.0);
    }

    json Answers(const LoadedScene& loaded) {
        OpenIfCreated();
        if (memory && memory->Refresh()) rule_stale = true;
        const bool known = memory && !memory->Categories().empty();
        if (known && (rule_stale || !rule)) {
            rule.emplace(memory->agent(), params.unknown_threshold);
            rule_stale = false;
        }
        // Every object at once: the agent's Recognize may run on many threads (agent.h), and
        // agent() is the latest committed state (Refresh above).
        std::vector<learning::Recognition> recognitions(loaded.views.size());
        if (known) {
            const learning::Agent& agent = memory->agent();
            const scene::UnknownRule& unknown = *rule;
            ParallelForDynamic(loaded.views.size(), params.threads, [&](std::size_t o) {
                if (loaded.views[o].keypoints.rows() > 0) {
                    recognitions[o] = unknown.Apply(agent.Recognize(loaded.views[o]));
                }
            });
        }
        json objects = json::array();
        for (std::size_t o = 0; o < loaded.views.size(); ++o) {
            json j = loaded.objects[o];
            const learning::Recognition& recognition = recognitions[o];
            j["category"] = recognition.category;
            j["unknown"] = recognition.category == learning::kUnknown;
            j["distance"] =
                recognition.ranking.empty() ? json(nullptr) : json(recognition.distance);
            if (rule && rule->threshold() > 0.0 && !recognition.ranking.empty()) {
                j["normalised_distance"] = rule->Normalised(recognition);
            }
            json ranking = json::array();
            for (std::size_t r = 0; r < recognition.ranking.size() && r < 5; ++r) {
                ranking.push_back({{"category", recognition.ranking[r].category},
                                   {"distance", recognition.ranking[r].distance}});
            }
            j["ranking"] = std::move(ranking);
            objects.push_back(std::move(j));
        }
        return objects;
    }

    json SceneJson(const LoadedScene& loaded, json objects, double recognition_ms) {
        const auto& cloud = *loaded.cloud;
        const auto& s = loaded.segmentation;
        return {{"name", loaded.name},
                {"source", loaded.source},
                {"points", cloud.size()},
                {"organized", cloud.organized()},
                {"width", cloud.width},
                {"height", cloud.height},
                {"image",
                 {{"width", loaded.image.width},
                  {"height", loaded.image.height},
                  {"view", loaded.image.camera ? "camera" : "top"},
                  {"url", "/api/scenes/" + loaded.name + "/image.png"}}},
                {"plane", {{"normal", Vec(s.plane.normal)}, {"d", s.plane.d}}},
                {"table_points", s.table_indices.size()},
                {"segmenter", scene::SegmenterName(params.segmentation.segmenter)},
                {"unknown_threshold", EffectiveThreshold()},
                {"timing_ms",
                 {{"segmentation", loaded.segmentation_ms},
                  {"features", loaded.features_ms},
                  {"recognition", recognition_ms}}},
                {"objects", std::move(objects)}};
    }

    json Recognized(const LoadedScene& loaded) {
        const auto started = Clock::now();
        json objects = Answers(loaded);
        return SceneJson(loaded, std::move(objects), Milliseconds(started));
    }

    json CategoriesJson() {
        OpenIfCreated();
        json list = json::array();
        if (memory) {
            for (const auto& c : memory->Categories()) {
                list.push_back({{"name", c.name}, {"instances", c.instances}});
            }
        }
        return list;
    }

    bool HasCategory(const std::string& name) {
        if (!memory) return false;
        for (const auto& c : memory->Categories()) {
            if (c.name == name) return true;
        }
        return false;
    }

    // ---- endpoints ----

    Response Status() {
        auto lock = LockMemory();
        OpenIfCreated();
        json j = {{"memory", params.memory.string()},
                  {"exists", memory.has_value()},
                  {"unknown_threshold", EffectiveThreshold()},
                  {"segmenter", scene::SegmenterName(params.segmentation.segmenter)},
                  {"scenes_folder", params.scenes.string()},
                  {"limits",
                   {{"max_body_bytes", params.limits.max_body_bytes},
                    {"max_upload_bytes", params.limits.max_upload_bytes},
                    {"max_points", params.limits.max_points},
                    {"max_uploads", params.max_uploads}}}};
        if (memory) {
            const memory::MemoryInfo info = memory->Info();
            j["method"] = info.method;
            j["categories"] = info.categories;
            j["instances"] = info.instances;
            j["generation"] = info.generation;
        } else {
            j["method"] = params.create->method.method;
            j["categories"] = 0;
            j["instances"] = 0;
            j["generation"] = 0;
        }
        return JsonResponse(200, j);
    }

    Response SceneList() {
        json list = json::array();
        for (const auto& name : FolderScenes()) {
            list.push_back({{"name", name}, {"source", "folder"}});
        }
        std::lock_guard lock(scenes_mutex);
        for (const auto& [name, cloud] : uploads) {
            list.push_back({{"name", name}, {"source", "upload"}, {"points", cloud->size()}});
        }
        return JsonResponse(200, {{"scenes", std::move(list)}});
    }

    Response Upload(const Request& request) {
        const auto name_it = request.query.find("name");
        if (name_it == request.query.end()) {
            throw InvalidArgument("upload: missing ?name=FILE.pcd (or .ply)");
        }
        const std::string name = CheckSceneName(name_it->second, params.limits);
        {
            std::lock_guard lock(scenes_mutex);
            if (uploads.count(name)) throw HttpError(409, "upload " + name + ": name in use");
            if (uploads.size() >= params.max_uploads) {
                throw InvalidArgument("upload " + name + ": the server keeps at most " +
                                      std::to_string(params.max_uploads) + " uploaded scenes");
            }
        }
        const auto names = FolderScenes();
        if (std::find(names.begin(), names.end(), name) != names.end()) {
            throw HttpError(409, "upload " + name + ": a scene of the scenes folder has this name");
        }
        const std::span<const std::uint8_t> bytes(
            reinterpret_cast<const std::uint8_t*>(request.body.data()), request.body.size());
        auto cloud =
            std::make_shared<const io::PointCloud>(ParseUpload(bytes, name, params.limits));
        // Segmented before it is kept: a scene without a table changes nothing.
        std::shared_ptr<const LoadedScene> loaded;
        try {
            loaded = Prepare(name, "upload", cloud);
        } catch (const InvalidInput& error) {
            throw InvalidArgument(std::string("upload ") + error.what());
        }
        {
            std::lock_guard lock(scenes_mutex);
            if (uploads.count(name)) throw HttpError(409, "upload " + name + ": name in use");
            if (uploads.size() >= params.max_uploads) {
                throw InvalidArgument("upload " + name + ": the server keeps at most " +
                                      std::to_string(params.max_uploads) + " uploaded scenes");
            }
            uploads[name] = cloud;
        }
        Remember(loaded);
        auto lock = LockMemory();
        return JsonResponse(201, Recognized(*loaded));
    }

    Response ShowScene(const std::string& name) {
        const auto loaded = Scene(name);
        auto lock = LockMemory();
        return JsonResponse(200, Recognized(*loaded));
    }

    // Teach (correct = false) or correct one object, then every object's new answer.
    Response Change(const Request& request, bool correct) {
        const ObjectRequest r = ParseObjectRequest(request.body, params.limits);
        const auto loaded = Scene(r.scene);
        const std::size_t objects = loaded->views.size();
        if (static_cast<std::size_t>(r.object) >= objects) {
            throw HttpError(404, "scene " + r.scene + ": no object " + std::to_string(r.object) +
                                     " (it has " + std::to_string(objects) + ")");
        }
        const features::ViewFeatures& view = loaded->views[static_cast<std::size_t>(r.object)];
        if (view.keypoints.rows() == 0) {
            throw InvalidArgument("scene " + r.scene + ": object " + std::to_string(r.object) +
                                  " has too few points to teach");
        }
        const std::string source = r.scene + "#" + std::to_string(r.object);
        const auto started = Clock::now();
        auto lock = LockMemory();
        OpenIfCreated();
        bool created_memory = false;
        if (!memory) {
            // The shared dictionary from this scene's objects, as `oe3d scene teach --create`.
            std::vector<features::ViewFeatures> usable;
            for (const auto& v : loaded->views) {
                if (v.keypoints.rows() > 0) usable.push_back(v);
            }
            const learning::AgentParams& create = *params.create;
            const FeatureMatrix pool = representation::NeedsPool(create.method.method)
                                           ? representation::StackPool(usable)
                                           : FeatureMatrix();
            try {
                memory.emplace(memory::Memory::Create(params.memory, create, pool,
                                                      r.scene + " (its objects)",
                                                      params.memory_timeout));
                created_memory = true;
            } catch (const InvalidInput&) {
                // Created by another process meanwhile: use that one.
                if (!fs::exists(params.memory)) throw;
                OpenIfCreated();
            }
        }
        std::string previous = learning::kUnknown;
        if (correct) {
            // A correction may name a new category: it is created, as teaching does.
            previous = memory->Categories().empty() ? std::string(learning::kUnknown)
                                                    : memory->Recognize(view).category;
        }
        const memory::TeachResult result =
            correct ? memory->Correct(view, r.category, source)
                    : memory->Teach(r.category, std::span(&view, 1), std::span(&source, 1));
        rule_stale = true;
        const double change_ms = Milliseconds(started);
        json scene_json = Recognized(*loaded);
        json change = {{"scene", r.scene},
                       {"object", r.object},
                       {"category", result.category},
                       {"created", result.created},
                       {"instances", result.category_instances},
                       {"memory_created", created_memory},
                       {"change_ms", change_ms},
                       {"round_trip_ms", Milliseconds(started)}};
        if (correct) change["previous_answer"] = previous;
        return JsonResponse(200, {{correct ? "corrected" : "taught", std::move(change)},
                                  {"categories", CategoriesJson()},
                                  {"scene", std::move(scene_json)}});
    }

    Response Forget(const Request& request) {
        const std::string category = ParseForgetRequest(request.body, params.limits);
        auto lock = LockMemory();
        OpenIfCreated();
        if (!HasCategory(category)) {
            throw HttpError(404, "category " + category + ": not in the memory");
        }
        memory->Forget(category);
        rule_stale = true;
        return JsonResponse(200, {{"forgotten", category}, {"categories", CategoriesJson()}});
    }

    Response Rename(const Request& request) {
        const RenameRequest r = ParseRenameRequest(request.body, params.limits);
        auto lock = LockMemory();
        OpenIfCreated();
        if (!HasCategory(r.from))
            throw HttpError(404, "category " + r.from + ": not in the memory");
        if (HasCategory(r.to)) {
            throw HttpError(409, "category " + r.to + ": exists (forget it or pick another name)");
        }
        memory->Rename(r.from, r.to);
        rule_stale = true;
        return JsonResponse(
            200, {{"renamed", {{"from", r.from}, {"to", r.to}}}, {"categories", CategoriesJson()}});
    }

    Response Categories() {
        auto lock = LockMemory();
        return JsonResponse(200, {{"categories", CategoriesJson()}});
    }

    Response Route(const Request& request) {
        const std::string& path = request.path;
        const std::string& method = request.method;
        const auto only = [&](const char* allowed) {
            if (method != allowed) {
                throw HttpError(405, "method " + method.substr(0, 16) + " not allowed on " +
                                         path.substr(0, 200) + " (use " + allowed + ")");
            }
        };
        if (path == "/api/status") {
            only("GET");
            return Status();
        }
        if (path == "/api/categories") {
            only("GET");
            return Categories();
        }
        if (path == "/api/teach" || path == "/api/correct") {
            only("POST");
            return Change(request, path == "/api/correct");
        }
        if (path == "/api/forget") {
            only("POST");
            return Forget(request);
        }
        if (path == "/api/rename") {
            only("POST");
            return Rename(request);
        }
        if (path == "/api/scenes") {
            if (method == "POST") return Upload(request);
            only("GET");
            return SceneList();
        }
        constexpr std::string_view prefix = "/api/scenes/";
        if (path.size() > prefix.size() && path.compare(0, prefix.size(), prefix) == 0) {
            only("GET");
            std::string rest = path.substr(prefix.size());
            const auto slash = rest.find('/');
            if (slash == std::string::npos) return ShowScene(rest);
            const std::string name = rest.substr(0, slash);
            const std::string part = rest.substr(slash + 1);
            if (part == "image.png") {
                const auto loaded = Scene(name);
                return {200, "image/png", loaded->png};
            }
            if (part == "points") {
                const auto loaded = Scene(name);
                return {200, "application/octet-stream",
                        EncodePoints(*loaded->cloud, loaded->segmentation, params.max_view_points)};
            }
        }
        throw HttpError(404, "no such endpoint: " + path.substr(0, 200));
    }
};

Api::Api(ServerParams params) : state_(std::make_unique<State>()) {
    params.Validate();
    state_->params = std::move(params);
    auto& p = state_->params;
    if (!p.scenes.empty()) {
        std::error_code error;
        if (!fs::is_directory(p.scenes, error)) {
            throw IoError(p.scenes.string() + ": scenes folder not found");
        }
    }
    if (fs::exists(p.memory)) {
        state_->memory.emplace(
            memory::Memory::Open(p.memory, memory::Mode::kWrite, p.memory_timeout));
        state_->extraction = state_->memory->params().Extraction();
    } else if (p.create) {
        state_->extraction = p.create->Extraction();
    } else {
        throw InvalidInput(p.memory.string() +
                           ": no such memory (create it with oe3d init, or serve --create)");
    }
    state_->extraction.threads = 1;
}

Api::~Api() = default;

const ServerParams& Api::params() const { return state_->params; }

Response Api::Handle(const Request& request) {
    try {
        return state_->Route(request);
    } catch (const HttpError& error) {
        return ErrorResponse(error.status, error.what());
    } catch (const InvalidArgument& error) {
        return ErrorResponse(400, error.what());
    } catch (const InvalidInput& error) {
        return ErrorResponse(400, error.what());
    } catch (const BusyError& error) {
        return ErrorResponse(503, error.what());
    } catch (const Error& error) {
        return ErrorResponse(500, error.what());
    } catch (const std::bad_alloc&) {
        return ErrorResponse(503, "out of memory");
    } catch (const std::exception& error) {
        return ErrorResponse(500, std::string("internal error: ") + error.what());
    } catch (...) {
        return ErrorResponse(500, "internal error");
    }
}

}  // namespace oe3d::server
