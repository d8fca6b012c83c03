// The memory file at the level of rows and blobs (private to src/memory): schema, header
// checks, atomic creation, transactions, checksummed blobs. Memory (memory.cpp) puts the agent
// on top of it; the tests drive it with their own blobs.
//
// Schema (user_version kSchemaVersion, application_id kApplicationId):
//   meta(key TEXT PRIMARY KEY, value TEXT)        method, pool, created, modified, generation
//   params(position INTEGER PRIMARY KEY, name, value)   AgentParams::Fields() in order
//   categories(id INTEGER PRIMARY KEY, name UNIQUE, position)   position = index in the agent
//   instances(id INTEGER PRIMARY KEY, category_id, ordinal, source, taught, features BLOB,
//             checksum)                          ordinal = index within the category
//   state(id = 1, blob BLOB, checksum)           Agent::Save
//   caches(id = 1, generation, blob, checksum)   Agent::SaveCaches as of that generation
//                                                (schema version 2 on; version 1 has none)
//   chunks(id INTEGER PRIMARY KEY, hash, length, refs, bytes)   schema version 3 on: the state
//                                                and caches contents in content-defined chunks;
//                                                their rows' blob is then a manifest (OEMF:
//                                                length, chunk ids), checksum that of the content
// Blob checksums are 64-bit (see Checksum); a mismatch is a FormatError. A change rewrites only
// the chunks whose bytes changed (a teach of bow: those around its category's part).
//
// Threading: one Store per thread (it is one connection).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "oe3d/core/bytes.h"
#include "sqlite_db.h"

namespace oe3d::memory::detail {

using Fields = std::vector<std::pair<std::string, std::string>>;

struct StoredCategory {
    std::int64_t id = 0;
    std::string name;
    int position = 0;
    int instances = 0;
};

struct StoredInstance {
    std::int64_t id = 0;
    int ordinal = 0;
    std::string source;
    std::string taught;
};

// Schema version 3: where a state or caches content is (its length, its chunks in order).
struct Manifest {
    std::uint64_t length = 0;
    std::vector<std::int64_t> chunks;
};

// A blob read into memory that is not zeroed first (a state or caches content of megabytes:
// zeroing it would touch every page twice), in AllocateLarge's memory (huge pages from 4 MiB on:
// docs/memory.md, a third of a recognition at 10,000 instances was page faults).
template <typename T>
struct DefaultInit : std::allocator<T> {
    template <typename U>
    struct rebind {
        using other = DefaultInit<U>;
    };
    using std::allocator<T>::allocator;
    T* allocate(std::size_t n) { return static_cast<T*>(AllocateLarge(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) noexcept { FreeLarge(p, n * sizeof(T)); }
    template <typename U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <typename U, typename... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};
using Content = std::vector<std::uint8_t, DefaultInit<std::uint8_t>>;

// A content as the pieces it is made of, in order (ByteWriter::Pieces); a content read or
// written whole is one piece.
using Pieces = std::span<const std::span<const std::uint8_t>>;

// 64-bit checksum of a blob (word-wise multiply-xorshift; not cryptographic).
std::uint64_t Checksum(std::span<const std::uint8_t> bytes);
// The same of the concatenation of `pieces` (without putting them together).
std::uint64_t Checksum(Pieces pieces);

// The checksum test of a state or caches content that was read without it, for the caller to
// run (Run) before it uses the content: Memory runs the tests on a second core while it decodes
// the contents on the first (the checksum of 17 MB took 9 % of a recognition at 10,000
// instances). Run throws the FormatError that the read would have thrown.
class PendingCheck {
  public:
    PendingCheck() = default;
    PendingCheck(std::uint64_t checksum, std::string failure)
        : checksum_(checksum), failure_(std::move(failure)) {}
    void Run(std::span<const std::uint8_t> content) const;

  private:
    std::uint64_t checksum_ = 0;
    std::string failure_;
};

// UTC now as ISO 8601 with milliseconds, e.g. 2026-12-14T17:02:03.123Z.
std::string NowUtc();

// Checks the first 100 bytes of `path` without SQLite: missing file IoError; empty, too short,
// not SQLite, another application's database, or a newer schema: FormatError. With
// `check_size`, also that the file holds every page its header announces (truncation); only
// meaningful while a lock keeps writers out. Returns the schema version.
int CheckFileHeader(const std::filesystem::path& path, bool check_size);

class Store {
  public:
    // Writes a complete new memory file at `path` atomically (a temporary file beside it, then
    // a hard link that fails when `path` exists: InvalidInput, nothing overwritten). `vfs`: the
    // SQLite VFS the file is written through (empty: the default).
    static void CreateFile(const std::filesystem::path& path, const Fields& meta,
                           const Fields& params, std::span<const std::uint8_t> state_blob,
                           std::span<const std::uint8_t> caches_blob, const std::string& vfs = {});
    // Opens and validates an existing memory (see memory.h for the errors) through `vfs`.
    static Store Open(const std::filesystem::path& path, bool writable, int timeout_ms,
                      const std::string& vfs = {});

    // A read transaction. Its first read on a read-only connection throws HotJournal when a
    // writer died mid-commit; RollBackHotJournal then restores the last committed state (through
    // a connection of its own that may write) and the transaction can be begun again.
    void BeginRead();
    void RollBackHotJournal();
    void BeginWrite();
    void Commit();
    // After a Commit of a change that threw: whether the change is in the file nonetheless (the
    // failure came past the commit point, e.g. the unlock once the journal was deleted), read
    // back as the generation and time of BumpGeneration; nullopt when that cannot be read.
    std::optional<bool> CommittedAfterAll(std::int64_t generation);
    void Rollback() noexcept;

    std::int64_t Generation();
    std::string Meta(const std::string& key);
    void SetMeta(const std::string& key, const std::string& value);
    Fields Params();
    // By position; `with_counts` false leaves instances 0 (no count of the instance rows).
    std::vector<StoredCategory> Categories(bool with_counts = true);
    std::optional<StoredCategory> FindCategory(const std::string& name);
    std::vector<StoredInstance> Instances(std::int64_t category_id);  // by ordinal
    // Calls visit(instance id, features blob) for each instance of the category by ordinal, the
    // blob checked against its checksum first; the blob is valid during the call only.
    void VisitFeatures(
        std::int64_t category_id,
        const std::function<void(std::int64_t, std::span<const std::uint8_t>)>& visit);
    // Up to `bytes` first bytes of an instance's features blob, without reading the rest.
    std::vector<std::uint8_t> FeaturesPrefix(std::int64_t instance_id, int bytes);
    // With `pending`, the content's checksum is not tested but put there (PendingCheck::Run).
    Content State(PendingCheck* pending = nullptr);
    // The caches blob if it was written for `generation` (none in a version 1 file).
    std::optional<Content> Caches(std::int64_t generation, PendingCheck* pending = nullptr);
    int SchemaVersion();
    std::int64_t StateBytes();
    std::int64_t CachesBytes();
    std::int64_t InstanceBytes();
    std::int64_t InstanceCount();

    // `previous`: the content the row holds now, if the caller has it (else empty): the chunks
    // of the parts the new content leaves as they were are reused without hashing them. It
    // must be exactly the stored content (a wrong one fails the next read's checksum). A piece
    // of `blob` that lies within a piece of `previous` (the same bytes in memory: a part a save
    // held where the loaded content has it, ByteWriter::PutShared) is known unchanged without
    // comparing it; the other pieces are compared with `previous` where their neighbours lead
    // (the start of `blob` to its start, the end to its end), and the old chunks between the
    // reused ones where a neighbour's shift would put them.
    void SetState(Pieces blob, Pieces previous = {});
    void SetCaches(std::int64_t generation, Pieces blob, Pieces previous = {});
    void SetState(std::span<const std::uint8_t> blob, std::span<const std::uint8_t> previous = {}) {
        SetState(Pieces(&blob, 1), previous.empty() ? Pieces() : Pieces(&previous, 1));
    }
    void SetCaches(std::int64_t generation, std::span<const std::uint8_t> blob,
                   std::span<const std::uint8_t> previous = {}) {
        SetCaches(generation, Pieces(&blob, 1), previous.empty() ? Pieces() : Pieces(&previous, 1));
    }
    // Inside a write transaction: brings an older file to kSchemaVersion (adds the caches
    // table). A no-op on a current file.
    void UpgradeSchema();
    // Rewrites the file with each table's pages together and without free pages (SQLite's
    // VACUUM: one atomic transaction under the exclusive lock; every row id, and so every
    // manifest, unchanged). Outside a transaction only.
    void Compact();
    std::int64_t AddCategory(const std::string& name, int position);
    void SetCategoryPosition(std::int64_t id, int position);
    void RenameCategory(std::int64_t id, const std::string& new_name);
    void RemoveCategory(std::int64_t id);
    std::int64_t AddInstance(std::int64_t category_id, int ordinal, const std::string& source,
                             std::span<const std::uint8_t> features);
    // generation + 1 and modified = now; returns the new generation.
    std::int64_t BumpGeneration();

    const std::filesystem::path& path() const { return db_.path(); }
    bool writable() const { return writable_; }

  private:
    Store(Database db, bool writable) : db_(std::move(db)), writable_(writable) {}
    // Row 1's blob of `table` (state, caches), checked against `checksum` (FormatError naming
    // `what` when it fails), or with `pending` the check put there.
    Content CheckedBlob(const char* table, std::int64_t checksum, const std::string& what,
                        PendingCheck* pending);
    // Schema version 3: the content length of `table`'s manifest; else its blob's length.
    std::int64_t ContentBytes(const char* table);
    // Schema version 3: the manifest in `table`'s row (empty when there is no row).
    Manifest StoredManifest(const char* table);
    Database db_;
    bool writable_ = false;
    bool in_transaction_ = false;
    std::string bumped_at_;  // the time the last BumpGeneration wrote
};

}  // namespace oe3d::memory::detail
