// Each view's features computed once: a cache on disk keyed by the view's content (every file it
// is read from, ViewContentHash) and the feature parameters, so that every method, fold, run and
// sweep configuration reuses them.
//
// Entries live in one folder (by default $XDG_CACHE_HOME/oe3d/features, else
// ~/.cache/oe3d/features; never beside the dataset), one file per (content hash,
// FeatureParams::Key()) named <key-hash>.oe3f. A file is tagged "OE3F" and versioned
// (kFeatureCacheVersion) and repeats the params key and content hash, which are checked on
// load; an entry that is truncated, corrupt, of another version or another key is recomputed
// and overwritten. Entries are written atomically (a unique temporary file, then rename), so
// concurrent processes sharing one folder never read half an entry.
//
// Threading: LoadFeatures parallelises over views itself; the compute function must be safe to
// call from several threads at once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "oe3d/features/features.h"

namespace oe3d::evaluation {

inline constexpr std::uint32_t kFeatureCacheVersion = 2;  // 2: ESF always, then the radius

// $XDG_CACHE_HOME/oe3d/features, else $HOME/.cache/oe3d/features.
std::filesystem::path DefaultCacheDir();

// 128-bit content hash of a byte string, as 32 hex digits (two independent 64-bit FNV-1a
// variants; not cryptographic, only to tell files apart).
std::string ContentHash(std::span<const std::uint8_t> bytes);

// The content hash of everything io::LoadCloud reads for a view: ContentHash of the file for
// .pcd, .ply and any file io::IsCloudFile does not know; for a Washington RGB-D crop view, of
// the hashes of its depth crop, colour crop, _loc.txt and mask (when present), so that a
// changed or added mask is a new entry.
std::string ViewContentHash(const std::filesystem::path& view);

// Reads the whole file; IoError naming it when it cannot.
std::vector<std::uint8_t> ReadFileBytes(const std::filesystem::path& file);

// Writes `bytes` to `file` atomically (temporary in the same folder, then rename).
void WriteFileAtomically(const std::filesystem::path& file, std::span<const std::uint8_t> bytes);

class FeatureCache {
  public:
    // `dir` is created when missing; `params_key` is FeatureParams::Key().
    FeatureCache(std::filesystem::path dir, std::string params_key);

    // The cached features of a file with this content hash, or nullopt when absent or unusable.
    std::optional<features::ViewFeatures> Load(const std::string& content_hash) const;
    void Store(const std::string& content_hash, const features::ViewFeatures& features) const;
    std::filesystem::path EntryPath(const std::string& content_hash) const;

    const std::filesystem::path& dir() const { return dir_; }

  private:
    std::filesystem::path dir_;
    std::string params_key_;
};

struct CacheStats {
    int hits = 0;
    int computed = 0;
    int corrupt = 0;  // entries found unusable and recomputed
};

// Computes the features of one view file (reads and runs the pipeline). The default used by
// the command line is io's loader + features::ExtractFeatures.
using ComputeFeatures = std::function<features::ViewFeatures(const std::filesystem::path&)>;

// Called with the features of file `index` and its content hash (ViewContentHash; empty when
// nothing is cached), once per file, from the worker threads (never twice at once for one file).
using FeaturesVisitor = std::function<void(std::size_t index, const std::string& content_hash,
                                           features::ViewFeatures&& features)>;

// The features of every file, from the cache when present, else computed (in parallel over
// `threads` threads, 0 = every core) and stored, each handed to `visit` and then dropped: the
// pass of LoadFeatures that keeps nothing (CachedFeatureSource, feature_source.h). With an empty
// cache_dir nothing is cached.
void VisitFeatures(std::span<const std::filesystem::path> files,
                   const features::FeatureParams& params, const std::filesystem::path& cache_dir,
                   int threads, const ComputeFeatures& compute, const FeaturesVisitor& visit,
                   CacheStats* stats = nullptr);

// The features of every file, in order, as VisitFeatures finds them.
std::vector<features::ViewFeatures> LoadFeatures(std::span<const std::filesystem::path> files,
                                                 const features::FeatureParams& params,
                                                 const std::filesystem::path& cache_dir,
                                                 int threads, const ComputeFeatures& compute,
                                                 CacheStats* stats = nullptr);

}  // namespace oe3d::evaluation
