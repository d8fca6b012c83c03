// What oe3d_ros does with a cloud, and its services, behind a C++17 interface: the library
// side of the node (C++20), between Debian's ROS 1 headers (C++17) and the library.
//
// Process segments a cloud as `oe3d scene recognize` segments a scene file
// (scene::SegmentTableTop with the same parameters) and answers every object with the memory as
// that command does (the memory's extraction parameters, scene::UnknownRule with the same
// threshold, the latest committed state: a change another process commits is picked up at the
// next cloud), so that the answers for a cloud equal the command's for the same points. The
// last `history` segmented clouds are kept with their objects' features, so that an object of
// any of them can be taught, corrected or sent as a cloud by its stamp.
//
// The memory is opened twice: a read-only connection for Process, and a writing one for the
// services (each change one transaction under the file's write lock, as every oe3d process
// takes it), so that a teach neither waits for a recognition nor blocks one, and `oe3d
// recognize` in another process may read at the same time.
//
// Threading: Process from one thread at a time (the node's worker); Label, Forget, Rename,
// Categories and ObjectClouds from any threads, concurrently with Process (they share the
// writing memory under a lock and the history under another).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cloud_message.h"
#include "settings.h"

namespace oe3d::ros_node {

struct ObjectResult {
    int index = 0;
    std::string category;  // "unknown" when rejected or nothing is known
    bool unknown = true;
    bool answered = false;  // false: too few points for features (no ranking)
    double distance = 0.0;
    double normalised_distance = 0.0;  // scene::UnknownRule::Normalised
    std::string nearest;
    int points = 0;
    std::array<float, 3> centroid{};
    std::array<float, 3> min{};
    std::array<float, 3> max{};
    float height = 0.0f;
    std::array<int, 4> box{};            // col_min, row_min, col_max, row_max
    std::vector<std::uint32_t> indices;  // pixels of the cloud (row * width + col), ascending
};

struct SceneResult {
    CloudProblem problem = CloudProblem::kNone;
    std::string reason;  // one line, when problem != kNone
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::array<float, 4> plane{};  // n, d
    int table_points = 0;
    std::vector<ObjectResult> objects;  // largest first
    double decode_ms = 0.0;
    double segmentation_ms = 0.0;
    double recognition_ms = 0.0;
    double memory_ms = 0.0;
};

// An object of a recent cloud to teach or correct.
struct LabelRequest {
    std::uint64_t stamp_ns = 0;  // 0 = the latest cloud segmented
    int index = -1;              // the object; < 0: the object at pixel (col, row)
    int col = 0;
    int row = 0;
    std::string category;
    bool correct = false;  // Memory::Correct instead of Memory::Teach
};

struct LabelResult {
    int index = 0;
    std::uint64_t stamp_ns = 0;
    bool created = false;
    int instances = 0;
};

struct CategoryEntry {
    std::string name;
    int instances = 0;
};

// One object's points in the cloud's frame.
struct ObjectCloud {
    std::vector<float> xyz;         // 3 per point
    std::vector<std::uint8_t> rgb;  // 3 per point
};

class Pipeline {
  public:
    // Opens the memory of settings.String("memory") (validated settings). Throws the
    // library's errors with one line: IoError for a missing file, FormatError, BusyError.
    explicit Pipeline(const Settings& settings);
    ~Pipeline();
    Pipeline(const Pipeline&) = delete;
    Pipeline& operator=(const Pipeline&) = delete;

    // One cloud (layout, size bytes of data) stamped stamp_ns from frame_id. Never throws for
    // a bad cloud: the result's problem and reason say why it was not segmented. Other
    // failures (the memory unreadable) throw.
    SceneResult Process(const CloudLayout& layout, const std::uint8_t* data, std::size_t size,
                        std::uint64_t stamp_ns, const std::string& frame_id);

    // Teaches (or corrects) one object of a kept cloud. Throws InvalidInput (no such cloud or
    // object, too few points), InvalidArgument (a bad category name), BusyError.
    LabelResult Label(const LabelRequest& request);
    void Forget(const std::string& category);
    void Rename(const std::string& old_name, const std::string& new_name);
    // The memory's categories (as `oe3d categories`) and its number of committed changes.
    std::vector<CategoryEntry> Categories(std::int64_t* generation);
    // The objects (every one when `indices` is empty) of a kept cloud; sets *stamp_ns to its
    // stamp and *frame_id to its frame.
    std::vector<ObjectCloud> ObjectClouds(std::uint64_t* stamp_ns,
                                          const std::vector<std::uint32_t>& indices,
                                          std::string* frame_id);

  private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace oe3d::ros_node
