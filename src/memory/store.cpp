#include "store.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <future>
#include <initializer_list>
#include <new>
#include <stdexcept>
#include <system_error>

#include "oe3d/core/bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/memory/memory.h"

namespace oe3d::memory::detail {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE params(position INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, value TEXT NOT NULL);
CREATE TABLE categories(id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE,
                        position INTEGER NOT NULL);
CREATE TABLE instances(id INTEGER PRIMARY KEY,
                       category_id INTEGER NOT NULL REFERENCES categories(id) ON DELETE CASCADE,
                       ordinal INTEGER NOT NULL, source TEXT NOT NULL, taught TEXT NOT NULL,
                       features BLOB NOT NULL, checksum INTEGER NOT NULL,
                       UNIQUE(category_id, ordinal));
CREATE TABLE state(id INTEGER PRIMARY KEY CHECK(id = 1), blob BLOB NOT NULL,
                   checksum INTEGER NOT NULL);
)sql";

// Schema version 2 adds the caches table (what version 1 recomputed at every load).
constexpr const char* kCachesTable = R"sql(
CREATE TABLE caches(id INTEGER PRIMARY KEY CHECK(id = 1), generation INTEGER NOT NULL,
                    blob BLOB NOT NULL, checksum INTEGER NOT NULL);
)sql";

// Schema version 3 stores the state and caches blobs in content-defined chunks (below): the
// state and caches rows hold a manifest (the content's length and its chunks' ids) and the
// checksum of the whole content; a chunk is shared by every manifest that holds it, and deleted
// when neither holds it any more (refs is always 1: kept for the files written with it, never
// updated, since SQLite rewrites a whole row, its bytes too, to change one column).
constexpr const char* kChunksTable = R"sql(
CREATE TABLE chunks(id INTEGER PRIMARY KEY, hash INTEGER NOT NULL, length INTEGER NOT NULL,
                    refs INTEGER NOT NULL, bytes BLOB NOT NULL);
CREATE UNIQUE INDEX chunks_by_content ON chunks(hash, length);
)sql";

// Content-defined chunking (a gear rolling hash, as FastCDC): a boundary wherever the hash of
// the last bytes has kMaskBits zero bits, at least kMinChunk and at most kMaxChunk apart. A change
// in one part of a blob (one category's instances, say) changes the chunks around it only; the
// rest are found again by content and not rewritten.
constexpr std::size_t kMinChunk = 8 * 1024;
constexpr std::size_t kMaxChunk = 256 * 1024;
constexpr std::uint64_t kMaskBits = 15;  // average chunk ~ kMinChunk + 32 KiB

const std::array<std::uint64_t, 256>& Gear() {
    static const std::array<std::uint64_t, 256> gear = [] {
        std::array<std::uint64_t, 256> table{};
        std::uint64_t x = 0x6f6533642d636463ull;  // splitmix64 from a fixed seed
        for (auto& value : table) {
            x += 0x9E3779B97F4A7C15ull;
            std::uint64_t z = x;
            z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
            z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
            value = z ^ (z >> 31);
        }
        return table;
    }();
    return gear;
}

// The end of each chunk of `bytes`, in order (the last is bytes.size()).
std::vector<std::size_t> ChunkEnds(std::span<const std::uint8_t> bytes) {
    const auto& gear = Gear();
    constexpr std::uint64_t mask = ((std::uint64_t{1} << kMaskBits) - 1) << (64 - kMaskBits);
    std::vector<std::size_t> ends;
    std::size_t start = 0;
    while (start < bytes.size()) {
        const std::size_t limit = std::min(bytes.size(), start + kMaxChunk);
        std::size_t i = std::min(limit, start + kMinChunk);
        std::uint64_t h = 0;
        for (; i < limit; ++i) {
            h = (h << 1) + gear[bytes[i]];
            if ((h & mask) == 0) {
                ++i;
                break;
            }
        }
        ends.push_back(i);
        start = i;
    }
    return ends;
}

std::vector<std::uint8_t> EncodeManifest(const Manifest& manifest) {
    ByteWriter out;
    out.Header("OEMF", 1);
    out.Put<std::uint64_t>(manifest.length);
    out.PutArray<std::int64_t>(manifest.chunks);
    return out.Release();
}

Manifest DecodeManifest(std::span<const std::uint8_t> bytes, const std::string& what) {
    ByteReader in(bytes, what);
    in.ExpectHeader("OEMF", 1);
    Manifest manifest;
    manifest.length = in.Get<std::uint64_t>();
    manifest.chunks = in.GetArray<std::int64_t>();
    in.ExpectEnd();
    if (manifest.length > (std::uint64_t{1} << 40)) in.Fail("implausible length");
    return manifest;
}

// Stores `content` as chunks, reusing those already stored with the same bytes (found by hash
// and length; a stored chunk is never updated in place: SQLite would rewrite its whole row).
// With `previous` (the content that the manifest `old` holds): the chunks of `old` that lie
// wholly within the bytes the two contents share at their start, or at their end, are taken
// as they are, without hashing them again (a teach changes a part in the middle: bow, one
// category's); only the rest is chunked. Returns the new manifest.
Manifest WriteChunks(Database& db, std::span<const std::uint8_t> content,
                     const Manifest* old = nullptr, std::span<const std::uint8_t> previous = {}) {
    Manifest manifest;
    manifest.length = content.size();
    std::vector<std::int64_t> head;  // old chunks reused at the start, in order
    std::vector<std::int64_t> tail;  // and at the end, in order
    std::size_t head_bytes = 0;
    std::size_t tail_bytes = 0;
    if (old != nullptr && !old->chunks.empty() && old->length == previous.size()) {
        const std::size_t shorter = std::min(content.size(), previous.size());
        std::size_t prefix = 0;
        while (prefix < shorter) {
            const std::size_t step = std::min<std::size_t>(4096, shorter - prefix);
            if (std::memcmp(content.data() + prefix, previous.data() + prefix, step) != 0) {
                while (content[prefix] == previous[prefix]) ++prefix;
                break;
            }
            prefix += step;
        }
        std::size_t suffix = 0;
        const std::size_t most = shorter - prefix;
        while (suffix < most) {
            const std::size_t step = std::min<std::size_t>(4096, most - suffix);
            if (std::memcmp(content.data() + content.size() - suffix - step,
                            previous.data() + previous.size() - suffix - step, step) != 0) {
                while (content[content.size() - 1 - suffix] ==
                       previous[previous.size() - 1 - suffix]) {
                    ++suffix;
                }
                break;
            }
            suffix += step;
        }
        std::vector<std::size_t> lengths;
        auto length_of = db.Prepare("SELECT length FROM chunks WHERE id = ?");
        for (const std::int64_t id : old->chunks) {
            length_of.Reset();
            length_of.Bind(1, id);
            lengths.push_back(length_of.Step() ? static_cast<std::size_t>(length_of.Int(0))
                                               : previous.size() + 1);  // never reused
        }
        std::size_t k = 0;
        while (k < lengths.size() && head_bytes + lengths[k] <= prefix) {
            head.push_back(old->chunks[k]);
            head_bytes += lengths[k++];
        }
        std::size_t j = lengths.size();
        while (j > k && tail_bytes + lengths[j - 1] <= suffix &&
               head_bytes + tail_bytes + lengths[j - 1] <= content.size()) {
            tail_bytes += lengths[--j];
            tail.insert(tail.begin(), old->chunks[j]);
        }
    }
    manifest.chunks = head;
    auto find = db.Prepare("SELECT id FROM chunks WHERE hash = ? AND length = ?");
    auto add = db.Prepare("INSERT INTO chunks(hash, length, refs, bytes) VALUES(?, ?, 1, ?)");
    const auto middle = content.subspan(head_bytes, content.size() - head_bytes - tail_bytes);
    std::size_t start = 0;
    for (const std::size_t end : ChunkEnds(middle)) {
        const auto chunk = middle.subspan(start, end - start);
        start = end;
        const auto hash = static_cast<std::int64_t>(Checksum(chunk) * 0xff51afd7ed558ccdull);
        const auto length = static_cast<std::int64_t>(chunk.size());
        find.Reset();
        find.Bind(1, hash).Bind(2, length);
        if (find.Step()) {
            manifest.chunks.push_back(find.Int(0));
        } else {
            add.Reset();
            add.Bind(1, hash).Bind(2, length).Bind(3, chunk).Run();
            manifest.chunks.push_back(db.LastInsertId());
        }
    }
    manifest.chunks.insert(manifest.chunks.end(), tail.begin(), tail.end());
    return manifest;
}

// The checksum of a content about to be written, computed on a second core while this one
// writes its chunks (a teach at 10,000 instances writes 16 MB of state and caches).
std::future<std::uint64_t> ChecksumOnAnotherCore(std::span<const std::uint8_t> content) {
    return std::async(std::launch::async, [content] { return Checksum(content); });
}

// Deletes the chunks of `old` that none of `live` holds.
void ReleaseChunks(Database& db, const Manifest& old, std::initializer_list<const Manifest*> live) {
    std::vector<std::int64_t> kept;
    for (const Manifest* manifest : live) {
        kept.insert(kept.end(), manifest->chunks.begin(), manifest->chunks.end());
    }
    std::sort(kept.begin(), kept.end());
    auto erase = db.Prepare("DELETE FROM chunks WHERE id = ?");
    for (const std::int64_t id : old.chunks) {
        if (std::binary_search(kept.begin(), kept.end(), id)) continue;
        erase.Reset();
        erase.Bind(1, id).Run();
    }
}

Content ReadChunks(Database& db, const Manifest& manifest, const std::string& what) {
    Content content(manifest.length);
    auto lengths = db.Prepare("SELECT length FROM chunks WHERE id = ?");
    BlobReader chunks(db, "chunks", "bytes");
    std::size_t at = 0;
    for (const std::int64_t id : manifest.chunks) {
        lengths.Reset();
        lengths.Bind(1, id);
        if (!lengths.Step()) {
            throw FormatError(db.path().string() + ": corrupted memory file: a chunk of " + what +
                              " is missing");
        }
        const auto length = static_cast<std::size_t>(lengths.Int(0));
        if (length > content.size() - at) {
            throw FormatError(db.path().string() + ": corrupted memory file: the chunks of " +
                              what + " are longer than it");
        }
        chunks.ReadInto(id, std::span(content).subspan(at, length), "a chunk of " + what);
        at += length;
    }
    if (at != content.size()) {
        throw FormatError(db.path().string() + ": corrupted memory file: the chunks of " + what +
                          " are shorter than it");
    }
    return content;
}

std::uint32_t BigEndian32(const unsigned char* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           std::uint32_t{p[3]};
}

void Configure(Database& db, bool writable) {
    db.Exec("PRAGMA foreign_keys=ON");
    if (writable) {
        // Rollback journal + full fsync: a commit that returned is on disk, and a closed memory
        // is a single file.
        db.Exec("PRAGMA journal_mode=DELETE");
        db.Exec("PRAGMA synchronous=FULL");
    } else {
    }
    // Reads map the file instead of copying every page into SQLite's page cache: a recognition
    // reads ~1.3 MB of state and caches at 200 instances (10 MB at 10,000), and each freshly
    // touched page of memory costs (measured: ~16 us per 4 KiB page fault on the development
    // VM). SQLite remaps at each read transaction, so other oe3d processes' commits and
    // rollbacks are safe; only a file cut short by something else while mapped would fault.
    // A writer maps too (SQLite still writes with write(2), so commits and their fsyncs are
    // what they were; the map only serves the pages it reads).
    db.Exec("PRAGMA mmap_size=1073741824");
}

void FsyncDirectory(const std::filesystem::path& dir) {
    const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

}  // namespace

std::uint64_t Checksum(std::span<const std::uint8_t> bytes) {
    std::uint64_t h = 0x9E3779B97F4A7C15ull ^ bytes.size();
    std::size_t i = 0;
    for (; i + 8 <= bytes.size(); i += 8) {
        std::uint64_t word;
        std::memcpy(&word, bytes.data() + i, 8);
        h ^= word;
        h *= 0xBF58476D1CE4E5B9ull;
        h ^= h >> 29;
    }
    for (; i < bytes.size(); ++i) {
        h ^= bytes[i];
        h *= 0x94D049BB133111EBull;
        h ^= h >> 31;
    }
    h ^= h >> 33;
    h *= 0xFF51AFD7ED558CCDull;
    h ^= h >> 33;
    return h;
}

std::string NowUtc() {
    const auto now = std::chrono::system_clock::now();
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch());
    const std::time_t seconds = static_cast<std::time_t>(ms.count() / 1000);
    std::tm tm{};
    gmtime_r(&seconds, &tm);
    std::array<char, 96> text{};
    std::snprintf(text.data(), text.size(), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ",
                  tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<int>(ms.count() % 1000));
    return text.data();
}

int CheckFileHeader(const std::filesystem::path& path, bool check_size) {
    const std::string name = path.string();
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (error || !std::filesystem::exists(status)) {
        throw IoError(name + ": no such memory file");
    }
    if (std::filesystem::is_directory(status)) {
        throw InvalidInput(name + ": is a folder, not an oe3d memory file");
    }
    std::ifstream file(path, std::ios::binary);
    if (!file) throw IoError(name + ": cannot read: " + std::strerror(errno));
    std::array<unsigned char, 100> header{};
    file.read(reinterpret_cast<char*>(header.data()), header.size());
    const auto got = file.gcount();
    if (got == 0) throw FormatError(name + ": not an oe3d memory (empty file)");
    if (got < 16 || std::memcmp(header.data(), "SQLite format 3", 16) != 0) {
        throw FormatError(name + ": not an oe3d memory (not an SQLite database)");
    }
    if (got < 100) throw FormatError(name + ": not an oe3d memory (truncated header)");
    const auto application_id = static_cast<std::int32_t>(BigEndian32(header.data() + 68));
    if (application_id != kApplicationId) {
        throw FormatError(name +
                          ": not an oe3d memory (an SQLite database of another application)");
    }
    const auto version = static_cast<std::int32_t>(BigEndian32(header.data() + 60));
    if (version > kSchemaVersion) {
        throw FormatError(name + ": memory schema version " + std::to_string(version) +
                          " is newer than this oe3d reads (" + std::to_string(kSchemaVersion) +
                          "); upgrade oe3d");
    }
    if (version < 1) throw FormatError(name + ": not an oe3d memory (no schema version)");
    if (!check_size) return version;
    std::uint64_t page_size = (std::uint64_t{header[16]} << 8) | header[17];
    if (page_size == 1) page_size = 65536;
    const std::uint32_t change_counter = BigEndian32(header.data() + 24);
    const std::uint32_t valid_for = BigEndian32(header.data() + 92);
    const std::uint64_t pages = BigEndian32(header.data() + 28);
    const auto size = std::filesystem::file_size(path, error);
    if (error) throw IoError(name + ": cannot read its size: " + error.message());
    if (change_counter == valid_for && size < pages * page_size) {
        throw FormatError(name + ": truncated memory file (" + std::to_string(size) +
                          " bytes, its header announces " + std::to_string(pages * page_size) +
                          ")");
    }
    if (size % page_size != 0) {
        throw FormatError(name + ": truncated memory file (" + std::to_string(size) +
                          " bytes is not a whole number of pages)");
    }
    return version;
}

void Store::CreateFile(const std::filesystem::path& path, const Fields& meta, const Fields& params,
                       std::span<const std::uint8_t> state_blob,
                       std::span<const std::uint8_t> caches_blob) {
    const std::string name = path.string();
    std::error_code error;
    if (std::filesystem::exists(std::filesystem::symlink_status(path, error))) {
        throw InvalidInput(name + ": already exists; refusing to overwrite it");
    }
    const auto dir = path.parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir, error)) {
        throw IoError(name + ": no such folder: " + dir.string());
    }
    // A temporary name beside the target, unique per process and call.
    static std::atomic<int> counter{0};
    std::string temp_name = ".";
    temp_name += path.filename().string();
    temp_name += ".init-";
    temp_name += std::to_string(::getpid());
    temp_name += '-';
    temp_name += std::to_string(counter++);
    const auto temp = (dir.empty() ? std::filesystem::path(".") : dir) / temp_name;
    try {
        {
            Database db(temp, false, true, 1000);
            db.Exec("PRAGMA journal_mode=DELETE");
            db.Exec("PRAGMA synchronous=FULL");
            db.Exec("PRAGMA application_id=" + std::to_string(kApplicationId));
            db.Exec("PRAGMA user_version=" + std::to_string(kSchemaVersion));
            db.Exec("BEGIN IMMEDIATE");
            db.Exec(kSchema);
            db.Exec(kCachesTable);
            db.Exec(kChunksTable);
            auto put_meta = db.Prepare("INSERT INTO meta(key, value) VALUES(?, ?)");
            for (const auto& [key, value] : meta) put_meta.Bind(1, key).Bind(2, value).Run();
            auto put_param = db.Prepare("INSERT INTO params(position, name, value) VALUES(?,?,?)");
            std::int64_t position = 0;
            for (const auto& [key, value] : params) {
                put_param.Bind(1, position++).Bind(2, key).Bind(3, value).Run();
            }
            db.Prepare("INSERT INTO state(id, blob, checksum) VALUES(1, ?, ?)")
                .Bind(1, EncodeManifest(WriteChunks(db, state_blob)))
                .Bind(2, static_cast<std::int64_t>(Checksum(state_blob)))
                .Run();
            db.Prepare("INSERT INTO caches(id, generation, blob, checksum) VALUES(1, 0, ?, ?)")
                .Bind(1, EncodeManifest(WriteChunks(db, caches_blob)))
                .Bind(2, static_cast<std::int64_t>(Checksum(caches_blob)))
                .Run();
            db.Exec("COMMIT");
        }
        if (::link(temp.c_str(), path.c_str()) != 0) {
            const int code = errno;
            if (code == EEXIST) {
                throw InvalidInput(name + ": already exists; refusing to overwrite it");
            }
            throw IoError(name + ": cannot create: " + std::strerror(code));
        }
        std::filesystem::remove(temp, error);
        FsyncDirectory(dir);
    } catch (...) {
        std::filesystem::remove(temp, error);
        std::filesystem::remove(temp.string() + "-journal", error);
        throw;
    }
}

Store Store::Open(const std::filesystem::path& path, bool writable, int timeout_ms) {
    CheckFileHeader(path, false);
    // Validate through a read-only connection first: whatever the file holds, this never
    // writes it. A hot journal left by a killed writer needs a writable connection to roll
    // back; that restores the last committed state, which is what every reader must see.
    auto validate = [&](Database& db) {
        db.Exec("BEGIN");
        try {
            auto check = db.Prepare(
                "SELECT (SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name IN "
                "('meta','params','categories','instances','state')), "
                "(SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'caches'), "
                "(SELECT count(*) FROM meta WHERE key IN ('method','generation')), "
                "(SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'chunks')");
            check.Step();
            // Under the shared lock: no writer mid-commit.
            const int version = CheckFileHeader(path, true);
            if (check.Int(0) != 5 || check.Int(1) != (version >= 2 ? 1 : 0) || check.Int(2) != 2 ||
                check.Int(3) != (version >= 3 ? 1 : 0)) {
                throw FormatError(path.string() + ": not an oe3d memory (tables missing)");
            }
        } catch (...) {
            db.Exec("ROLLBACK");
            throw;
        }
        db.Exec("COMMIT");
    };
    try {
        Database reader(path, true, false, timeout_ms);
        validate(reader);
        if (!writable) {
            Configure(reader, false);
            return Store(std::move(reader), false);
        }
    } catch (const IoError& error) {
        // SQLITE_READONLY_ROLLBACK: a hot journal; recover through a writable connection.
        std::error_code missing;
        if (!std::filesystem::exists(path.string() + "-journal", missing)) throw;
        Database recover(path, false, false, timeout_ms);
        validate(recover);
        if (!writable) {
            Database reader(path, true, false, timeout_ms);
            Configure(reader, false);
            return Store(std::move(reader), false);
        }
    }
    Database db(path, false, false, timeout_ms);
    Configure(db, true);
    return Store(std::move(db), true);
}

void Store::BeginRead() {
    db_.Exec("BEGIN");
    in_transaction_ = true;
}

void Store::BeginWrite() {
    if (!writable_) throw InvalidArgument(path().string() + ": opened read-only");
    db_.Exec("BEGIN IMMEDIATE");
    in_transaction_ = true;
}

void Store::Commit() {
    db_.Exec("COMMIT");
    in_transaction_ = false;
}

void Store::Rollback() noexcept {
    if (!in_transaction_) return;
    in_transaction_ = false;
    sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

std::int64_t Store::Generation() {
    const std::string text = Meta("generation");
    std::int64_t value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error != std::errc() || end != text.data() + text.size() || text.empty()) {
        throw FormatError(path().string() + ": corrupted memory file: bad generation '" + text +
                          "'");
    }
    return value;
}

std::string Store::Meta(const std::string& key) {
    auto query = db_.Prepare("SELECT value FROM meta WHERE key = ?");
    query.Bind(1, key);
    return query.Step() ? query.Text(0) : std::string();
}

void Store::SetMeta(const std::string& key, const std::string& value) {
    db_.Prepare("INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)")
        .Bind(1, key)
        .Bind(2, value)
        .Run();
}

Fields Store::Params() {
    Fields fields;
    auto query = db_.Prepare("SELECT name, value FROM params ORDER BY position");
    while (query.Step()) fields.emplace_back(query.Text(0), query.Text(1));
    return fields;
}

std::vector<StoredCategory> Store::Categories(bool with_counts) {
    std::vector<StoredCategory> categories;
    auto query = db_.Prepare(
        with_counts ? "SELECT c.id, c.name, c.position, (SELECT count(*) FROM instances i WHERE "
                      "i.category_id = c.id) FROM categories c ORDER BY c.position, c.id"
                    : "SELECT c.id, c.name, c.position, 0 FROM categories c "
                      "ORDER BY c.position, c.id");
    while (query.Step()) {
        categories.push_back({query.Int(0), query.Text(1), static_cast<int>(query.Int(2)),
                              static_cast<int>(query.Int(3))});
    }
    return categories;
}

std::optional<StoredCategory> Store::FindCategory(const std::string& name) {
    auto query = db_.Prepare(
        "SELECT c.id, c.name, c.position, (SELECT count(*) FROM instances i WHERE "
        "i.category_id = c.id) FROM categories c WHERE c.name = ?");
    query.Bind(1, name);
    if (!query.Step()) return std::nullopt;
    return StoredCategory{query.Int(0), query.Text(1), static_cast<int>(query.Int(2)),
                          static_cast<int>(query.Int(3))};
}

std::vector<StoredInstance> Store::Instances(std::int64_t category_id) {
    std::vector<StoredInstance> instances;
    auto query = db_.Prepare(
        "SELECT id, ordinal, source, taught FROM instances WHERE category_id = ? ORDER BY ordinal");
    query.Bind(1, category_id);
    while (query.Step()) {
        StoredInstance instance{query.Int(0), static_cast<int>(query.Int(1)), query.Text(2),
                                query.Text(3)};
        if (instance.ordinal != static_cast<int>(instances.size())) {
            throw FormatError(path().string() + ": corrupted memory file: instance " +
                              std::to_string(instance.id) + " out of order");
        }
        instances.push_back(std::move(instance));
    }
    return instances;
}

void Store::VisitFeatures(
    std::int64_t category_id,
    const std::function<void(std::int64_t, std::span<const std::uint8_t>)>& visit) {
    auto query = db_.Prepare(
        "SELECT id, ordinal, features, checksum FROM instances WHERE category_id = ? "
        "ORDER BY ordinal");
    query.Bind(1, category_id);
    for (std::int64_t ordinal = 0; query.Step(); ++ordinal) {
        const std::int64_t id = query.Int(0);
        const auto blob = query.BlobView(2);
        if (query.Int(1) != ordinal) {
            throw FormatError(path().string() + ": corrupted memory file: instance " +
                              std::to_string(id) + " out of order");
        }
        if (static_cast<std::int64_t>(Checksum(blob)) != query.Int(3)) {
            throw FormatError(path().string() + ": corrupted memory file: instance " +
                              std::to_string(id) + " fails its checksum");
        }
        visit(id, blob);
    }
}

std::vector<std::uint8_t> Store::FeaturesPrefix(std::int64_t instance_id, int bytes) {
    return db_.ReadBlob("instances", "features", instance_id, bytes);
}

void PendingCheck::Run(std::span<const std::uint8_t> content) const {
    if (Checksum(content) != checksum_) throw FormatError(failure_);
}

Content Store::CheckedBlob(const char* table, std::int64_t checksum, const std::string& what,
                           PendingCheck* pending) {
    const auto row = db_.ReadBlob(table, "blob", 1);
    Content blob;
    if (SchemaVersion() >= 3) {
        blob = ReadChunks(db_, DecodeManifest(row, path().string() + ": " + what), what);
    } else {
        blob.assign(row.begin(), row.end());
    }
    PendingCheck check(
        static_cast<std::uint64_t>(checksum),
        path().string() + ": corrupted memory file: " + what + " fails its checksum");
    if (pending != nullptr) {
        *pending = std::move(check);
    } else {
        check.Run(blob);
    }
    return blob;
}

Content Store::State(PendingCheck* pending) {
    auto query = db_.Prepare("SELECT checksum FROM state WHERE id = 1");
    if (!query.Step()) {
        throw FormatError(path().string() + ": corrupted memory file: no agent state");
    }
    return CheckedBlob("state", query.Int(0), "agent state", pending);
}

std::optional<Content> Store::Caches(std::int64_t generation, PendingCheck* pending) {
    if (SchemaVersion() < 2) return std::nullopt;
    auto query = db_.Prepare("SELECT generation, checksum FROM caches WHERE id = 1");
    if (!query.Step() || query.Int(0) != generation) return std::nullopt;
    return CheckedBlob("caches", query.Int(1), "the caches blob", pending);
}

int Store::SchemaVersion() {
    auto query = db_.Prepare("PRAGMA user_version");
    return query.Step() ? static_cast<int>(query.Int(0)) : 0;
}

std::int64_t Store::ContentBytes(const char* table) {
    if (SchemaVersion() >= 3) {
        const auto manifest = DecodeManifest(db_.ReadBlob(table, "blob", 1),
                                             path().string() + ": " + table + " manifest");
        return static_cast<std::int64_t>(manifest.length);
    }
    auto query = db_.Prepare(std::string("SELECT length(blob) FROM ") + table + " WHERE id = 1");
    return query.Step() ? query.Int(0) : 0;
}

std::int64_t Store::StateBytes() { return ContentBytes("state"); }

std::int64_t Store::CachesBytes() {
    if (SchemaVersion() < 2) return 0;
    return ContentBytes("caches");
}

Manifest Store::StoredManifest(const char* table) {
    auto query = db_.Prepare(std::string("SELECT blob FROM ") + table + " WHERE id = 1");
    if (!query.Step()) return {};
    return DecodeManifest(query.Blob(0), path().string() + ": " + table + " manifest");
}

std::int64_t Store::InstanceBytes() {
    auto query = db_.Prepare("SELECT coalesce(sum(length(features)), 0) FROM instances");
    return query.Step() ? query.Int(0) : 0;
}

std::int64_t Store::InstanceCount() {
    auto query = db_.Prepare("SELECT count(*) FROM instances");
    return query.Step() ? query.Int(0) : 0;
}

void Store::SetState(std::span<const std::uint8_t> blob, std::span<const std::uint8_t> previous) {
    if (SchemaVersion() < 3) throw std::logic_error("memory: SetState before UpgradeSchema");
    const Manifest old = StoredManifest("state");
    auto checksum = ChecksumOnAnotherCore(blob);
    const Manifest fresh = WriteChunks(db_, blob, &old, previous);
    db_.Prepare("UPDATE state SET blob = ?, checksum = ? WHERE id = 1")
        .Bind(1, EncodeManifest(fresh))
        .Bind(2, static_cast<std::int64_t>(checksum.get()))
        .Run();
    const Manifest other = StoredManifest("caches");
    ReleaseChunks(db_, old, {&fresh, &other});
}

void Store::SetCaches(std::int64_t generation, std::span<const std::uint8_t> blob,
                      std::span<const std::uint8_t> previous) {
    if (SchemaVersion() < 3) throw std::logic_error("memory: SetCaches before UpgradeSchema");
    const Manifest old = StoredManifest("caches");
    auto checksum = ChecksumOnAnotherCore(blob);
    const Manifest fresh = WriteChunks(db_, blob, &old, previous);
    db_.Prepare("INSERT OR REPLACE INTO caches(id, generation, blob, checksum) VALUES(1, ?, ?, ?)")
        .Bind(1, generation)
        .Bind(2, EncodeManifest(fresh))
        .Bind(3, static_cast<std::int64_t>(checksum.get()))
        .Run();
    const Manifest other = StoredManifest("state");
    ReleaseChunks(db_, old, {&fresh, &other});
}

void Store::UpgradeSchema() {
    const int version = SchemaVersion();
    if (version >= kSchemaVersion) return;
    if (version < 2) {
        // No caches yet: an empty row of generation -1, which no generation matches.
        db_.Exec(kCachesTable);
        db_.Exec("INSERT INTO caches(id, generation, blob, checksum) VALUES(1, -1, x'', 0)");
    }
    // Version 3: the blobs move into chunks (the rows keep their generation and checksum).
    db_.Exec(kChunksTable);
    for (const char* table : {"state", "caches"}) {
        auto query = db_.Prepare(std::string("SELECT blob FROM ") + table + " WHERE id = 1");
        if (!query.Step()) continue;
        const auto blob = query.Blob(0);
        db_.Prepare(std::string("UPDATE ") + table + " SET blob = ? WHERE id = 1")
            .Bind(1, EncodeManifest(WriteChunks(db_, blob)))
            .Run();
    }
    db_.Exec("PRAGMA user_version=" + std::to_string(kSchemaVersion));
}

std::int64_t Store::AddCategory(const std::string& name, int position) {
    db_.Prepare("INSERT INTO categories(name, position) VALUES(?, ?)")
        .Bind(1, name)
        .Bind(2, std::int64_t{position})
        .Run();
    return db_.LastInsertId();
}

void Store::SetCategoryPosition(std::int64_t id, int position) {
    db_.Prepare("UPDATE categories SET position = ? WHERE id = ?")
        .Bind(1, std::int64_t{position})
        .Bind(2, id)
        .Run();
}

void Store::RenameCategory(std::int64_t id, const std::string& new_name) {
    db_.Prepare("UPDATE categories SET name = ? WHERE id = ?").Bind(1, new_name).Bind(2, id).Run();
}

void Store::RemoveCategory(std::int64_t id) {
    db_.Prepare("DELETE FROM instances WHERE category_id = ?").Bind(1, id).Run();
    db_.Prepare("DELETE FROM categories WHERE id = ?").Bind(1, id).Run();
}

std::int64_t Store::AddInstance(std::int64_t category_id, int ordinal, const std::string& source,
                                std::span<const std::uint8_t> features) {
    db_.Prepare(
           "INSERT INTO instances(category_id, ordinal, source, taught, features, checksum) "
           "VALUES(?, ?, ?, ?, ?, ?)")
        .Bind(1, category_id)
        .Bind(2, std::int64_t{ordinal})
        .Bind(3, source)
        .Bind(4, NowUtc())
        .Bind(5, features)
        .Bind(6, static_cast<std::int64_t>(Checksum(features)))
        .Run();
    return db_.LastInsertId();
}

std::int64_t Store::BumpGeneration() {
    const std::int64_t generation = Generation() + 1;
    SetMeta("generation", std::to_string(generation));
    SetMeta("modified", NowUtc());
    return generation;
}

}  // namespace oe3d::memory::detail
