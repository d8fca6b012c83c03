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

// Where a stretch of a new content is known to hold the bytes of the previous one.
struct Same {
    std::size_t at;      // in the new content
    std::size_t was_at;  // in the previous content
    std::size_t length;
};

// A content in pieces read by offset.
class Joined {
  public:
    explicit Joined(Pieces pieces) {
        std::size_t at = 0;
        for (const auto piece : pieces) {
            if (piece.empty()) continue;
            pieces_.push_back(piece);
            starts_.push_back(at);
            at += piece.size();
        }
        size_ = at;
    }
    std::size_t size() const { return size_; }
    // The longest run of bytes from `offset` that lies in one piece (empty at the end).
    std::span<const std::uint8_t> RunAt(std::size_t offset) const {
        if (offset >= size_) return {};
        const auto k = static_cast<std::size_t>(
            std::upper_bound(starts_.begin(), starts_.end(), offset) - starts_.begin() - 1);
        return pieces_[k].subspan(offset - starts_[k]);
    }
    // How many first bytes of `bytes` equal this content's from `offset` on.
    std::size_t CommonPrefix(std::size_t offset, std::span<const std::uint8_t> bytes) const {
        std::size_t matched = 0;
        while (matched < bytes.size()) {
            const auto run = RunAt(offset + matched);
            const std::size_t step = std::min(run.size(), bytes.size() - matched);
            if (step == 0) break;
            if (std::memcmp(run.data(), bytes.data() + matched, step) != 0) {
                std::size_t i = 0;
                while (run[i] == bytes[matched + i]) ++i;
                return matched + i;
            }
            matched += step;
        }
        return matched;
    }
    // How many last bytes of `bytes` equal this content's before `end`.
    std::size_t CommonSuffix(std::size_t end, std::span<const std::uint8_t> bytes) const {
        std::size_t matched = 0;
        while (matched < bytes.size() && matched < end) {
            // The bytes of the piece that holds byte end - matched - 1, up to it.
            const std::size_t last = end - matched - 1;
            const auto k = static_cast<std::size_t>(
                std::upper_bound(starts_.begin(), starts_.end(), last) - starts_.begin() - 1);
            const auto run = pieces_[k].first(last - starts_[k] + 1);
            const std::size_t step = std::min(run.size(), bytes.size() - matched);
            const auto* mine = bytes.data() + bytes.size() - matched - step;
            if (std::memcmp(run.data() + run.size() - step, mine, step) != 0) {
                std::size_t i = 0;
                while (run[run.size() - 1 - i] == bytes[bytes.size() - 1 - matched - i]) ++i;
                return matched + i;
            }
            matched += step;
        }
        return matched;
    }

    // True when bytes [at, at + size) equal `other`'s [other_at, other_at + size).
    bool Equal(std::size_t at, const Joined& other, std::size_t other_at, std::size_t size) const {
        if (at + size > size_ || other_at + size > other.size_) return false;
        std::size_t done = 0;
        while (done < size) {
            const auto mine = RunAt(at + done);
            const auto theirs = other.RunAt(other_at + done);
            const std::size_t step = std::min({mine.size(), theirs.size(), size - done});
            if (std::memcmp(mine.data(), theirs.data(), step) != 0) return false;
            done += step;
        }
        return true;
    }

  private:
    std::vector<std::span<const std::uint8_t>> pieces_;
    std::vector<std::size_t> starts_;
    std::size_t size_ = 0;
};

// The stretches of `content` that hold `previous`'s bytes: each piece that lies within a piece
// of `previous` (the same memory, so the same bytes, at the offset that piece had); each other
// piece that equals `previous` byte for byte where its neighbour's stretch leads (the start of
// the content leads to the start of `previous`, the end to its end); and of a piece that does
// not, its first bytes that equal what its left neighbour leads to and its last bytes that
// equal what its right neighbour leads to. In increasing order, not overlapping.
std::vector<Same> SameStretches(Pieces content, Pieces previous, const Joined& old) {
    struct Known {
        const std::uint8_t* data;
        std::size_t size;
        std::size_t at;
    };
    std::vector<Known> known;  // previous's pieces by address
    std::size_t at = 0;
    for (const auto piece : previous) {
        if (!piece.empty()) known.push_back({piece.data(), piece.size(), at});
        at += piece.size();
    }
    const auto less = std::less<const std::uint8_t*>();
    std::sort(known.begin(), known.end(),
              [&](const Known& a, const Known& b) { return less(a.data, b.data); });
    const auto locate = [&](std::span<const std::uint8_t> piece) -> std::optional<std::size_t> {
        auto it = std::upper_bound(
            known.begin(), known.end(), piece.data(),
            [&](const std::uint8_t* p, const Known& k) { return less(p, k.data); });
        if (piece.empty() || it == known.begin()) return std::nullopt;
        --it;
        const auto offset = static_cast<std::size_t>(piece.data() - it->data);
        if (offset > it->size || piece.size() > it->size - offset) return std::nullopt;
        return it->at + offset;
    };
    const std::size_t n = content.size();
    // Per piece: where in `previous` the whole piece is (held or equal), else how many first
    // and last bytes are (prefix from prefix_at, suffix up to suffix_end).
    std::vector<std::optional<std::size_t>> whole(n);
    std::vector<std::size_t> prefix(n, 0), prefix_at(n, 0), suffix(n, 0), suffix_end(n, 0);
    for (std::size_t k = 0; k < n; ++k) whole[k] = locate(content[k]);
    std::optional<std::size_t> leads = 0;  // where the next piece would continue in `previous`
    for (std::size_t k = 0; k < n; ++k) {
        const auto piece = content[k];
        if (whole[k]) {
            leads = *whole[k] + piece.size();
            continue;
        }
        if (!leads) continue;
        const std::size_t matched = old.CommonPrefix(*leads, piece);
        if (matched == piece.size()) {
            whole[k] = *leads;
            *leads += piece.size();
            continue;
        }
        prefix[k] = matched;
        prefix_at[k] = *leads;
        leads.reset();
    }
    std::optional<std::size_t> trails = old.size();  // where the piece before would end
    for (std::size_t k = n; k-- > 0;) {
        const auto piece = content[k];
        if (whole[k]) {
            trails = *whole[k];
            continue;
        }
        if (!trails) continue;
        const std::size_t most = piece.size() - prefix[k];
        const std::size_t matched = old.CommonSuffix(*trails, piece.subspan(prefix[k], most));
        if (matched == piece.size()) {
            whole[k] = *trails - piece.size();
            trails = whole[k];
            continue;
        }
        suffix[k] = matched;
        suffix_end[k] = *trails;
        trails.reset();
    }
    std::vector<Same> same;
    const auto add = [&](Same stretch) {
        if (stretch.length == 0) return;
        if (!same.empty() && same.back().at + same.back().length == stretch.at &&
            same.back().was_at + same.back().length == stretch.was_at) {
            same.back().length += stretch.length;
        } else {
            same.push_back(stretch);
        }
    };
    at = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t size = content[k].size();
        if (whole[k]) {
            add({at, *whole[k], size});
        } else {
            add({at, prefix_at[k], prefix[k]});
            add({at + size - suffix[k], suffix_end[k] - suffix[k], suffix[k]});
        }
        at += size;
    }
    return same;
}

// Stores `content` as chunks, reusing those already stored with the same bytes (found by hash
// and length; a stored chunk is never updated in place: SQLite would rewrite its whole row).
// With `previous` (the content that the manifest `old` holds): the chunks of `old` that lie
// wholly within a stretch the two contents share (SameStretches: the parts a save held where
// the previous content has them, and what equals it at the start and the end) are taken as
// they are, without hashing them again (a teach changes a few parts: bow, one category's);
// only the rest is put together and chunked. Returns the new manifest.
Manifest WriteChunks(Database& db, Pieces content, const Manifest* old = nullptr,
                     Pieces previous = {}) {
    Manifest manifest;
    std::size_t length = 0;
    for (const auto piece : content) length += piece.size();
    manifest.length = length;
    std::size_t previous_length = 0;
    for (const auto piece : previous) previous_length += piece.size();
    // (offset in the new content, old chunk id, length) of every chunk reused as it is.
    struct Reused {
        std::size_t at;
        std::int64_t id;
        std::size_t length;
    };
    std::vector<Reused> reused;
    if (old != nullptr && !old->chunks.empty() && old->length == previous_length) {
        std::vector<std::size_t> starts;  // of old's chunks, and its end
        auto length_of = db.Prepare("SELECT length FROM chunks WHERE id = ?");
        std::size_t at = 0;
        bool known = true;
        for (const std::int64_t id : old->chunks) {
            length_of.Reset();
            length_of.Bind(1, id);
            if (!length_of.Step()) {
                known = false;  // never reused
                break;
            }
            starts.push_back(at);
            at += static_cast<std::size_t>(length_of.Int(0));
        }
        starts.push_back(at);
        if (known && at == previous_length) {
            const Joined was(previous);
            std::vector<std::size_t> index;  // of each reused chunk in old
            for (const Same& stretch : SameStretches(content, previous, was)) {
                auto k = static_cast<std::size_t>(
                    std::lower_bound(starts.begin(), starts.end() - 1, stretch.was_at) -
                    starts.begin());
                for (; k + 1 < starts.size() && starts[k + 1] <= stretch.was_at + stretch.length;
                     ++k) {
                    reused.push_back({stretch.at + (starts[k] - stretch.was_at), old->chunks[k],
                                      starts[k + 1] - starts[k]});
                    index.push_back(k);
                }
            }
            // Between two reused chunks (or before the first, after the last) the old chunks
            // between theirs are tried where either neighbour's shift would put them, and the
            // whole content's (an insertion earlier, a change later): each is compared byte for
            // byte there (a mismatch costs a few bytes), and taken when equal. So a change at
            // the end (a counter) does not make the whole stretch after an insertion new.
            const Joined now(content);
            std::vector<Reused> filled;
            const auto shift_of = [&](std::size_t r) {
                return static_cast<std::ptrdiff_t>(reused[r].at) -
                       static_cast<std::ptrdiff_t>(starts[index[r]]);
            };
            const auto overall =
                static_cast<std::ptrdiff_t>(length) - static_cast<std::ptrdiff_t>(previous_length);
            for (std::size_t r = 0; r <= reused.size(); ++r) {
                const std::size_t gap_from = r == 0 ? 0 : reused[r - 1].at + reused[r - 1].length;
                const std::size_t gap_to = r == reused.size() ? length : reused[r].at;
                const std::size_t first = r == 0 ? 0 : index[r - 1] + 1;
                const std::size_t last = r == reused.size() ? old->chunks.size() : index[r];
                if (r > 0) filled.push_back(reused[r - 1]);
                if (gap_to <= gap_from || last <= first) continue;
                std::vector<std::ptrdiff_t> shifts{overall, 0};
                if (r > 0) shifts.push_back(shift_of(r - 1));
                if (r < reused.size()) shifts.push_back(shift_of(r));
                std::size_t free_from = gap_from;
                for (std::size_t k = first; k < last; ++k) {
                    const std::size_t size = starts[k + 1] - starts[k];
                    for (const std::ptrdiff_t shift : shifts) {
                        const std::ptrdiff_t place = static_cast<std::ptrdiff_t>(starts[k]) + shift;
                        if (place < static_cast<std::ptrdiff_t>(free_from) ||
                            static_cast<std::size_t>(place) + size > gap_to) {
                            continue;
                        }
                        if (now.Equal(static_cast<std::size_t>(place), was, starts[k], size)) {
                            filled.push_back(
                                {static_cast<std::size_t>(place), old->chunks[k], size});
                            free_from = static_cast<std::size_t>(place) + size;
                            break;
                        }
                    }
                }
            }
            reused = std::move(filled);
        }
    }
    auto find = db.Prepare("SELECT id FROM chunks WHERE hash = ? AND length = ?");
    auto add = db.Prepare("INSERT INTO chunks(hash, length, refs, bytes) VALUES(?, ?, 1, ?)");
    // Bytes [from, to) of the content put together (only the stretches chunked afresh).
    std::vector<std::uint8_t> gather;
    const auto chunk_afresh = [&](std::size_t from, std::size_t to) {
        if (to <= from) return;
        std::span<const std::uint8_t> middle;
        gather.clear();
        std::size_t at = 0;
        for (const auto piece : content) {
            const std::size_t end = at + piece.size();
            if (end > from && at < to) {
                const std::size_t first = std::max(from, at) - at;
                const std::size_t last = std::min(to, end) - at;
                if (at <= from && end >= to) {
                    middle = piece.subspan(first, last - first);  // within one piece: no copy
                    break;
                }
                gather.insert(gather.end(), piece.begin() + static_cast<std::ptrdiff_t>(first),
                              piece.begin() + static_cast<std::ptrdiff_t>(last));
            }
            at = end;
        }
        if (middle.empty()) middle = gather;
        std::size_t start = 0;
        for (const std::size_t end : ChunkEnds(middle)) {
            const auto chunk = middle.subspan(start, end - start);
            start = end;
            const auto hash = static_cast<std::int64_t>(Checksum(chunk) * 0xff51afd7ed558ccdull);
            const auto chunk_length = static_cast<std::int64_t>(chunk.size());
            find.Reset();
            find.Bind(1, hash).Bind(2, chunk_length);
            if (find.Step()) {
                manifest.chunks.push_back(find.Int(0));
            } else {
                add.Reset();
                add.Bind(1, hash).Bind(2, chunk_length).Bind(3, chunk).Run();
                manifest.chunks.push_back(db.LastInsertId());
            }
        }
    };
    std::size_t done = 0;
    for (const Reused& chunk : reused) {
        chunk_afresh(done, chunk.at);
        manifest.chunks.push_back(chunk.id);
        done = chunk.at + chunk.length;
    }
    chunk_afresh(done, length);
    return manifest;
}

// The checksum of a content about to be written, computed on a second core while this one
// writes its chunks (a teach at 10,000 instances writes 16 MB of state and caches).
std::future<std::uint64_t> ChecksumOnAnotherCore(Pieces content) {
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

std::uint64_t Checksum(std::span<const std::uint8_t> bytes) { return Checksum(Pieces(&bytes, 1)); }

std::uint64_t Checksum(Pieces pieces) {
    std::size_t length = 0;
    for (const auto piece : pieces) length += piece.size();
    std::uint64_t h = 0x9E3779B97F4A7C15ull ^ length;
    const auto mix_word = [&h](std::uint64_t word) {
        h ^= word;
        h *= 0xBF58476D1CE4E5B9ull;
        h ^= h >> 29;
    };
    // The words of the concatenation: a word that spans two pieces is put together in `carry`.
    std::array<std::uint8_t, 8> carry{};
    std::size_t carried = 0;
    std::size_t words_left = length / 8;  // the last length % 8 bytes are mixed byte by byte
    for (const auto piece : pieces) {
        std::size_t i = 0;
        while (carried > 0 && carried < 8 && i < piece.size() && words_left > 0) {
            carry[carried++] = piece[i++];
        }
        if (carried == 8) {
            std::uint64_t word;
            std::memcpy(&word, carry.data(), 8);
            mix_word(word);
            carried = 0;
            --words_left;
        }
        for (; words_left > 0 && i + 8 <= piece.size(); i += 8, --words_left) {
            std::uint64_t word;
            std::memcpy(&word, piece.data() + i, 8);
            mix_word(word);
        }
        // What is left of the piece: the start of a word that spans into the next piece, or
        // the tail (fewer than 8 bytes in all, possibly over several pieces).
        for (; i < piece.size(); ++i) carry[carried++] = piece[i];
    }
    for (std::size_t i = 0; i < carried; ++i) {
        h ^= carry[i];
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
                       std::span<const std::uint8_t> caches_blob, const std::string& vfs) {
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
            Database db(temp, false, true, 1000, vfs);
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
                .Bind(1, EncodeManifest(WriteChunks(db, Pieces(&state_blob, 1))))
                .Bind(2, static_cast<std::int64_t>(Checksum(state_blob)))
                .Run();
            db.Prepare("INSERT INTO caches(id, generation, blob, checksum) VALUES(1, 0, ?, ?)")
                .Bind(1, EncodeManifest(WriteChunks(db, Pieces(&caches_blob, 1))))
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
    } catch (const IoError& failure) {
        std::filesystem::remove(temp, error);
        std::filesystem::remove(temp.string() + "-journal", error);
        // SQLite's errors name the temporary file, which the user never named: name the memory.
        const std::string what = failure.what();
        if (what.rfind(temp.string(), 0) != 0) throw;
        throw IoError(name + ": cannot create" + what.substr(temp.string().size()));
    } catch (...) {
        std::filesystem::remove(temp, error);
        std::filesystem::remove(temp.string() + "-journal", error);
        throw;
    }
}

Store Store::Open(const std::filesystem::path& path, bool writable, int timeout_ms,
                  const std::string& vfs) {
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
        Database reader(path, true, false, timeout_ms, vfs);
        validate(reader);
        if (!writable) {
            Configure(reader, false);
            return Store(std::move(reader), false);
        }
    } catch (const IoError& error) {
        // SQLITE_READONLY_ROLLBACK: a hot journal; recover through a writable connection.
        std::error_code missing;
        if (!std::filesystem::exists(path.string() + "-journal", missing)) throw;
        Database recover(path, false, false, timeout_ms, vfs);
        validate(recover);
        if (!writable) {
            Database reader(path, true, false, timeout_ms, vfs);
            Configure(reader, false);
            return Store(std::move(reader), false);
        }
    }
    Database db(path, false, false, timeout_ms, vfs);
    Configure(db, true);
    return Store(std::move(db), true);
}

void Store::BeginRead() {
    db_.Exec("BEGIN");
    in_transaction_ = true;
}

void Store::RollBackHotJournal() {
    // SQLite rolls a hot journal back when a connection that may write takes its first lock.
    Database recover(db_.path(), false, false, db_.timeout_ms(), db_.vfs());
    recover.Exec("BEGIN");
    recover.Prepare("SELECT count(*) FROM sqlite_schema").Step();
    recover.Exec("COMMIT");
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

std::optional<bool> Store::CommittedAfterAll(std::int64_t generation) {
    Rollback();  // whatever is left of the transaction
    try {
        BeginRead();
        const bool committed = Generation() == generation && Meta("modified") == bumped_at_;
        Commit();
        return committed;
    } catch (const Error&) {
        Rollback();
        return std::nullopt;
    }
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

void Store::SetState(Pieces blob, Pieces previous) {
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

void Store::SetCaches(std::int64_t generation, Pieces blob, Pieces previous) {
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

void Store::Compact() {
    if (!writable_) throw InvalidArgument(path().string() + ": opened read-only");
    if (in_transaction_) throw std::logic_error("memory: Compact inside a transaction");
    db_.Exec("VACUUM");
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
        const std::span<const std::uint8_t> whole(blob);
        db_.Prepare(std::string("UPDATE ") + table + " SET blob = ? WHERE id = 1")
            .Bind(1, EncodeManifest(WriteChunks(db_, Pieces(&whole, 1))))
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
    bumped_at_ = NowUtc();
    SetMeta("modified", bumped_at_);
    return generation;
}

}  // namespace oe3d::memory::detail
