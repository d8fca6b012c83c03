// The perceptual memory: a learning::Agent persisted in one SQLite file (e.g. kitchen.oe3d),
// so that what a robot was taught survives restarts, crashes and power loss, and several
// processes (a teaching console, a recogniser) can share it.
//
// File contents (schema version kSchemaVersion, PRAGMA user_version; PRAGMA application_id
// kApplicationId): the method and every parameter it was created with (AgentParams::Fields),
// the categories (name, number of instances, position in the agent), one row per instance
// (keypoints, spin images, colour histogram, source path, time taught), the agent's state blob
// (Agent::Save: shared dictionary, topic model state, category dictionaries) and its caches blob
// (Agent::SaveCaches: each instance's words and representation, topic vectors, distance scales),
// each blob with a checksum. Reopening restores the agent exactly: recognition after reopening
// gives the same answers and distances, bit for bit, for every method. Recognition reads the
// state and the caches only, and no instance's spin images (but for race, which compares them);
// a teach (or correct) reads and checks the instances of the categories it needs and no others
// (learning::Agent::FeaturesNeededToTeach: none for bow, lda, esf; hybrid and generic: every
// instance, their generic histograms are recomputed from the spin images after every change of
// topics), forget, rename and update-topics every instance.
//
// Schema versions: 2 adds the caches; 3 stores the state and caches blobs in content-defined
// chunks, so that a change writes only the chunks whose bytes changed (docs/memory.md). A
// version 1 file is read (its agent recomputed from the spin images at each load, as version 1
// did), a version 2 file read as it is; either becomes version 3 at its first change.
//
// Durability: rollback journal (journal_mode=DELETE) with synchronous=FULL, so a call that
// returned has reached the disk and a closed memory is one file a user can copy. Each mutating
// call (Teach, Correct, Forget, Rename, UpdateTopics) is one transaction: take the write lock
// (waiting up to `timeout`, then BusyError), re-read the state if another process committed
// since this object last read it, modify, write, commit. A process killed half-way leaves the
// memory exactly as it was before the call.
//
// Safety: Open never creates a file. It checks the file's header itself (SQLite magic,
// application_id, schema version) before SQLite touches it, so a file that is not a memory, an
// empty or truncated file, or a memory from a newer schema is a one-line FormatError and the
// file is left byte-for-byte untouched. Corrupted contents are FormatError too (SQLite's own
// checks plus the blob checksums).
//
// Threading: a Memory is one connection; use it from one thread at a time (give each thread
// its own Memory, as each process has its own). Any number of Memory objects, in any number of
// processes, may share one file: one writer at a time, readers never see a half-written state.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "oe3d/core/types.h"
#include "oe3d/features/features.h"
#include "oe3d/learning/agent.h"

namespace oe3d::memory {

inline constexpr std::int32_t kApplicationId = 0x4F453344;  // "OE3D"
inline constexpr std::int32_t kSchemaVersion = 3;
inline constexpr std::chrono::milliseconds kDefaultTimeout{10000};

enum class Mode {
    kRead,   // recognition and queries only; never writes the file
    kWrite,  // every call; the write lock is taken per call, not for the object's lifetime
};

struct TeachResult {
    std::string category;
    bool created = false;                    // the category was new
    int category_instances = 0;              // instances of `category` after the call
    std::vector<std::int64_t> instance_ids;  // the rows written, one per view, in order
};

// What Memory::Compact did: the file's size before and after.
struct CompactResult {
    std::int64_t bytes_before = 0;
    std::int64_t bytes_after = 0;
};

struct CategoryInfo {
    std::string name;
    int instances = 0;
};

struct InstanceInfo {
    std::int64_t id = 0;  // the instance's row, as TeachResult::instance_ids
    std::string category;
    int ordinal = 0;     // position within its category (the agent's instance index)
    std::string source;  // where the view came from, as given to Teach (may be empty)
    std::string taught;  // UTC, ISO 8601
    int keypoints = 0;   // spin images stored
};

struct MemoryInfo {
    std::filesystem::path path;
    int schema_version = 0;  // of the file (an older one is upgraded at its first change)
    std::string method;
    std::vector<std::pair<std::string, std::string>> params;  // AgentParams::Fields()
    int categories = 0;
    int instances = 0;
    std::int64_t file_bytes = 0;
    std::int64_t state_bytes = 0;     // the agent's state blob
    std::int64_t caches_bytes = 0;    // the agent's caches blob (0 in a version 1 file)
    std::int64_t instance_bytes = 0;  // keypoints + spin images + colour of every instance
    std::int64_t generation = 0;      // number of committed changes since creation
    std::string created;              // UTC, ISO 8601
    std::string modified;             // UTC, ISO 8601
    std::string pool;                 // where the pool came from (as given to Create)
};

class Memory {
  public:
    // Creates a new memory at `path` with a new agent built from `params` and `pool` (the
    // pool views' spin images, may be empty for race). `pool_source` is recorded for Info.
    // The file appears atomically, complete or not at all; an existing file is never
    // overwritten (InvalidInput). Throws InvalidArgument for bad params.
    //
    // `vfs`, here and in Open: the SQLite VFS (virtual file system, sqlite3_vfs_register) the
    // file is read and written through, by name; empty (the default) is SQLite's own. The tests
    // inject I/O errors through one (docs/faults.md); an unknown name is InvalidArgument.
    static Memory Create(const std::filesystem::path& path, const learning::AgentParams& params,
                         const FeatureMatrix& pool, const std::string& pool_source = "",
                         std::chrono::milliseconds timeout = kDefaultTimeout,
                         const std::string& vfs = {});
    // Opens an existing memory. Missing file: IoError; not a memory, newer schema, truncated
    // or corrupted: FormatError; the write lock (or a read during a commit) not obtained
    // within `timeout`: BusyError. The agent is loaded on first use.
    static Memory Open(const std::filesystem::path& path, Mode mode,
                       std::chrono::milliseconds timeout = kDefaultTimeout,
                       const std::string& vfs = {});

    ~Memory();
    Memory(Memory&&) noexcept;
    Memory& operator=(Memory&&) noexcept;

    // Teaches `views` as instances of `category` (created when new). `sources` names where each
    // view came from (a file path, "scene.pcd#3"); empty, or one per view.
    TeachResult Teach(const std::string& category, std::span<const features::ViewFeatures> views,
                      std::span<const std::string> sources = {});
    // Recognizes with the latest committed state (re-reads it if another process changed it).
    learning::Recognition Recognize(const features::ViewFeatures& view);
    // The teacher's correction: `view` is an instance of `true_category` (stored as one).
    TeachResult Correct(const features::ViewFeatures& view, const std::string& true_category,
                        const std::string& source = "");
    // Removes a category and its instances. Unknown category: InvalidInput.
    void Forget(const std::string& category);
    // Unknown `old_name` or an existing `new_name`: InvalidInput.
    void Rename(const std::string& old_name, const std::string& new_name);
    // Re-learns the shared topics from every stored instance (no-op for methods without them).
    void UpdateTopics();
    // Rewrites the file so that each table's pages lie together and no free page is left: the
    // state and caches, which every command reads, are read from consecutive pages again (a
    // memory taught one view at a time scatters them among the instances' pages). Nothing it
    // holds changes (every answer and byte read is the same). One atomic step under the write
    // lock (waiting up to the timeout; BusyError past it); it needs free disk space about the
    // file's size, in the folder and in the temporary folder. Read-only memory:
    // InvalidArgument.
    CompactResult Compact();

    // Answered from the tables, without loading the agent. Categories in the agent's order.
    std::vector<CategoryInfo> Categories();
    // Every instance (of `category` only, unless empty), by category in the agent's order, then
    // as taught. Unknown category: InvalidInput.
    std::vector<InstanceInfo> Instances(const std::string& category = "");
    MemoryInfo Info();
    // The parameters the memory was created with (from the tables; cheap).
    const learning::AgentParams& params() const;

    // The agent as of the latest committed state (loads or re-reads it when needed), with every
    // instance's spin images.
    const learning::Agent& agent();
    // Re-reads the state if another process committed since; true when it did.
    bool Refresh();
    // The threads the agent recognizes and recomputes with (core/parallel.h): kEveryCore (the
    // default: a memory serves the process it is opened in) every core, kParamsThreads the
    // memory's `threads` parameter. Not stored in the file; no answer depends on it.
    void SetThreads(int threads);

    const std::filesystem::path& path() const;
    Mode mode() const;

  private:
    struct State;
    explicit Memory(std::unique_ptr<State> state);
    std::unique_ptr<State> state_;
};

}  // namespace oe3d::memory
