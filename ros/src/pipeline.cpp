#include "pipeline.h"

#include <chrono>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <span>

#include "cloud_decoding.h"
#include "oe3d/core/error.h"
#include "oe3d/memory/memory.h"
#include "oe3d/scene/recognition.h"
#include "oe3d/scene/segmentation.h"
#include "segmentation_settings.h"

namespace oe3d::ros_node {
namespace {

using Clock = std::chrono::steady_clock;

double Milliseconds(Clock::time_point since) {
    return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

std::array<float, 3> Array(const Eigen::Vector3f& v) { return {v.x(), v.y(), v.z()}; }

// "12.000000345" for a stamp in nanoseconds.
std::string StampText(std::uint64_t stamp_ns) {
    char text[40];
    std::snprintf(text, sizeof text, "%llu.%09llu",
                  static_cast<unsigned long long>(stamp_ns / 1000000000ull),
                  static_cast<unsigned long long>(stamp_ns % 1000000000ull));
    return text;
}

// A segmented cloud kept for the services.
struct Frame {
    std::uint64_t stamp_ns = 0;
    std::string frame_id;
    scene::Segmentation segmentation;
    bool organized = false;
    std::vector<features::ViewFeatures> views;  // per object; empty for one too small
};

}  // namespace

struct Pipeline::State {
    scene::SegmentationParams segmentation;
    double unknown_threshold = 0.0;
    int threads = 2;
    std::size_t history_size = 8;
    memory::Memory reader;  // Process only

    std::mutex writer_lock;
    memory::Memory writer;

    std::mutex history_lock;
    std::deque<std::shared_ptr<const Frame>> history;  // oldest first

    State(const Settings& settings, memory::Memory read, memory::Memory write)
        : segmentation(SegmentationOf(settings)),
          unknown_threshold(settings.Double("unknown_threshold")),
          threads(settings.Int("threads")),
          history_size(static_cast<std::size_t>(settings.Int("history"))),
          reader(std::move(read)),
          writer(std::move(write)) {}

    // The kept cloud stamped stamp_ns (0: the latest). InvalidInput when none is.
    std::shared_ptr<const Frame> Find(std::uint64_t stamp_ns) {
        std::lock_guard guard(history_lock);
        if (history.empty()) throw InvalidInput("no cloud has been segmented yet");
        if (stamp_ns == 0) return history.back();
        for (const auto& frame : history) {
            if (frame->stamp_ns == stamp_ns) return frame;
        }
        throw InvalidInput("no cloud stamped " + StampText(stamp_ns) + " among the last " +
                           std::to_string(history.size()) + " segmented (stamps " +
                           StampText(history.front()->stamp_ns) + " to " +
                           StampText(history.back()->stamp_ns) + ")");
    }

    void Keep(std::shared_ptr<const Frame> frame) {
        std::lock_guard guard(history_lock);
        history.push_back(std::move(frame));
        while (history.size() > history_size) history.pop_front();
    }
};

Pipeline::Pipeline(const Settings& settings) {
    settings.Validate();
    const std::string& path = settings.String("memory");
    const auto timeout =
        std::chrono::milliseconds(static_cast<long>(settings.Double("timeout") * 1000.0));
    auto reader = memory::Memory::Open(path, memory::Mode::kRead, timeout);
    auto writer = memory::Memory::Open(path, memory::Mode::kWrite, timeout);
    // Parallel over the objects of a cloud, one thread per object.
    reader.SetThreads(1);
    state_ = std::make_unique<State>(settings, std::move(reader), std::move(writer));
    // Load the agent now, so that the first cloud does not pay for it (and a memory that
    // cannot be read fails at start-up).
    state_->reader.agent();
}

Pipeline::~Pipeline() = default;

SceneResult Pipeline::Process(const CloudLayout& layout, const std::uint8_t* data, std::size_t size,
                              std::uint64_t stamp_ns, const std::string& frame_id) {
    State& s = *state_;
    SceneResult result;
    result.width = layout.width;
    result.height = layout.height;
    auto started = Clock::now();
    io::PointCloud cloud;
    try {
        cloud = DecodeCloud(layout, data, size);
    } catch (const BadCloud& bad) {
        result.problem = bad.problem();
        result.reason = bad.what();
        return result;
    }
    result.decode_ms = Milliseconds(started);

    started = Clock::now();
    auto frame = std::make_shared<Frame>();
    frame->stamp_ns = stamp_ns;
    frame->frame_id = frame_id;
    frame->organized = cloud.organized();
    try {
        frame->segmentation = scene::SegmentTableTop(cloud, s.segmentation);
    } catch (const InvalidInput& error) {
        result.problem = CloudProblem::kNoTable;
        result.reason = error.what();
        return result;
    }
    result.segmentation_ms = Milliseconds(started);
    const scene::Segmentation& segmentation = frame->segmentation;

    // The latest committed state (re-read when another process, or this node's services,
    // changed it), and the unknown rule for it, as `oe3d scene recognize` builds them.
    started = Clock::now();
    const learning::Agent& agent = s.reader.agent();
    const scene::UnknownRule rule(agent, s.unknown_threshold);
    result.memory_ms = Milliseconds(started);

    started = Clock::now();
    auto answers =
        scene::RecognizeObjects(segmentation, agent, s.reader.params().Extraction(), s.threads);
    result.objects.resize(segmentation.objects.size());
    frame->views.resize(segmentation.objects.size());
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        const scene::SegmentedObject& object = segmentation.objects[o];
        ObjectResult& r = result.objects[o];
        learning::Recognition recognition;  // unknown, no ranking: an object without features
        if (answers[o].features.keypoints.rows() > 0) {
            recognition = rule.Apply(std::move(answers[o].recognition));
        }
        r.index = static_cast<int>(o);
        r.category = recognition.category;
        r.unknown = recognition.category == learning::kUnknown;
        r.answered = !recognition.ranking.empty();
        r.distance = recognition.distance;
        r.normalised_distance = rule.Normalised(recognition);
        r.nearest = r.answered ? recognition.ranking.front().category : "";
        r.points = static_cast<int>(object.indices.size());
        r.centroid = Array(object.centroid);
        r.min = Array(object.min);
        r.max = Array(object.max);
        r.height = object.height;
        if (object.box) {
            r.box = {object.box->col_min, object.box->row_min, object.box->col_max,
                     object.box->row_max};
        }
        r.indices.reserve(object.indices.size());
        for (int i : object.indices) {
            r.indices.push_back(
                static_cast<std::uint32_t>(cloud.pixel[static_cast<std::size_t>(i)]));
        }
        frame->views[o] = std::move(answers[o].features);
    }
    result.recognition_ms = Milliseconds(started);
    result.plane = {segmentation.plane.normal.x(), segmentation.plane.normal.y(),
                    segmentation.plane.normal.z(), segmentation.plane.d};
    result.table_points = static_cast<int>(segmentation.table_indices.size());
    s.Keep(std::move(frame));
    return result;
}

LabelResult Pipeline::Label(const LabelRequest& request) {
    State& s = *state_;
    const auto frame = s.Find(request.stamp_ns);
    const auto& objects = frame->segmentation.objects;
    const std::string where = "cloud " + StampText(frame->stamp_ns);
    if (objects.empty()) throw InvalidInput(where + " has no objects");
    int index = request.index;
    if (index < 0) {
        if (!frame->organized) throw InvalidInput(where + ": pixels need an organized cloud");
        // The rule of `oe3d scene teach --labels COLxROW=...`: the smallest image box containing
        // the pixel, else the nearest box.
        const std::string label =
            std::to_string(request.col) + "x" + std::to_string(request.row) + "=object";
        index = scene::ResolveLabels(label, frame->segmentation).begin()->first;
    } else if (index >= static_cast<int>(objects.size())) {
        throw InvalidInput(where + ": no object " + std::to_string(index) + " (it has " +
                           std::to_string(objects.size()) + " objects)");
    }
    const features::ViewFeatures& view = frame->views[static_cast<std::size_t>(index)];
    if (view.keypoints.rows() == 0) {
        throw InvalidInput(where + ": object " + std::to_string(index) +
                           " has too few points to teach");
    }
    if (request.category.empty() || request.category == learning::kUnknown) {
        throw InvalidArgument("'" + request.category + "' cannot be a category name");
    }
    const std::string source =
        "ros:" + frame->frame_id + "@" + StampText(frame->stamp_ns) + "#" + std::to_string(index);
    memory::TeachResult taught;
    {
        std::lock_guard guard(s.writer_lock);
        taught = request.correct
                     ? s.writer.Correct(view, request.category, source)
                     : s.writer.Teach(request.category, std::span(&view, 1), std::span(&source, 1));
    }
    return {index, frame->stamp_ns, taught.created, taught.category_instances};
}

void Pipeline::Forget(const std::string& category) {
    std::lock_guard guard(state_->writer_lock);
    state_->writer.Forget(category);
}

void Pipeline::Rename(const std::string& old_name, const std::string& new_name) {
    std::lock_guard guard(state_->writer_lock);
    state_->writer.Rename(old_name, new_name);
}

std::vector<CategoryEntry> Pipeline::Categories(std::int64_t* generation) {
    std::lock_guard guard(state_->writer_lock);
    std::vector<CategoryEntry> entries;
    for (const auto& c : state_->writer.Categories()) entries.push_back({c.name, c.instances});
    if (generation) *generation = state_->writer.Info().generation;
    return entries;
}

std::vector<ObjectCloud> Pipeline::ObjectClouds(std::uint64_t* stamp_ns,
                                                const std::vector<std::uint32_t>& indices,
                                                std::string* frame_id) {
    const auto frame = state_->Find(*stamp_ns);
    *stamp_ns = frame->stamp_ns;
    *frame_id = frame->frame_id;
    const auto& objects = frame->segmentation.objects;
    std::vector<std::uint32_t> wanted = indices;
    if (wanted.empty()) {
        for (std::size_t o = 0; o < objects.size(); ++o)
            wanted.push_back(static_cast<std::uint32_t>(o));
    }
    std::vector<ObjectCloud> clouds;
    for (std::uint32_t o : wanted) {
        if (o >= objects.size()) {
            throw InvalidInput("cloud " + StampText(frame->stamp_ns) + ": no object " +
                               std::to_string(o) + " (it has " + std::to_string(objects.size()) +
                               " objects)");
        }
        const io::PointCloud& cloud = objects[o].cloud;
        ObjectCloud out;
        out.xyz.reserve(3 * cloud.size());
        out.rgb.reserve(3 * cloud.size());
        for (std::size_t i = 0; i < cloud.size(); ++i) {
            out.xyz.insert(out.xyz.end(), cloud.points[i].data(), cloud.points[i].data() + 3);
            if (cloud.has_colour()) {
                out.rgb.insert(out.rgb.end(), cloud.colours[i].begin(), cloud.colours[i].end());
            } else {
                out.rgb.insert(out.rgb.end(), {0, 0, 0});
            }
        }
        clouds.push_back(std::move(out));
    }
    return clouds;
}

}  // namespace oe3d::ros_node
