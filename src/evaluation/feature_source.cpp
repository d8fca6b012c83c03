#include "oe3d/evaluation/feature_source.h"

#include <cstring>
#include <limits>
#include <utility>

#include "oe3d/core/error.h"

namespace oe3d::evaluation {

namespace {

constexpr std::size_t kHashDigits = 32;  // ContentHash: two 64-bit hashes in hex

FeatureCache CacheIn(const std::filesystem::path& dir, const features::FeatureParams& params) {
    if (dir.empty()) {
        throw InvalidArgument(
            "cached feature source: no cache folder (without a cache the features are held in "
            "memory)");
    }
    params.Validate();
    return FeatureCache(dir, params.Key());
}

}  // namespace

std::size_t MemoryFeatureSource::SpinImageRows(std::size_t view) const {
    return static_cast<std::size_t>(features_[view].spin_images.rows());
}

CachedFeatureSource::CachedFeatureSource(std::vector<std::filesystem::path> files,
                                         const features::FeatureParams& params,
                                         std::filesystem::path cache_dir, int threads,
                                         ComputeFeatures compute, CacheStats* stats)
    : files_(std::move(files)),
      cache_(CacheIn(cache_dir, params)),
      compute_(std::move(compute)),
      hashes_(files_.size() * kHashDigits),
      rows_(files_.size(), 0) {
    VisitFeatures(
        files_, params, cache_dir, threads, compute_,
        [&](std::size_t i, const std::string& hash, features::ViewFeatures&& features) {
            if (hash.size() != kHashDigits) {
                throw IoError(files_[i].string() + ": unexpected content hash '" + hash + "'");
            }
            if (features.spin_images.rows() > std::numeric_limits<std::uint32_t>::max()) {
                throw InvalidInput(files_[i].string() + ": too many keypoints");
            }
            std::memcpy(&hashes_[i * kHashDigits], hash.data(), kHashDigits);
            rows_[i] = static_cast<std::uint32_t>(features.spin_images.rows());
        },
        stats);
}

std::string CachedFeatureSource::Hash(std::size_t view) const {
    return std::string(&hashes_[view * kHashDigits], kHashDigits);
}

features::ViewFeatures CachedFeatureSource::Get(std::size_t view) const {
    const auto hash = Hash(view);
    if (auto cached = cache_.Load(hash)) return std::move(*cached);
    // The entry was removed or spoilt after the constructor checked it: recompute it from the
    // same content, or refuse when the view itself changed (its features would not be the ones
    // the evaluation started with).
    const auto& file = files_[view];
    if (ViewContentHash(file) != hash) {
        throw IoError(file.string() + ": changed since its features were read (" +
                      cache_.EntryPath(hash).string() + " is gone); run the evaluation again");
    }
    auto features = compute_(file);
    cache_.Store(hash, features);
    ++recomputed_;
    return features;
}

FeatureMatrix StackSpinImages(const FeatureSource& source, std::span<const std::size_t> views) {
    Eigen::Index rows = 0;
    for (const auto v : views) rows += static_cast<Eigen::Index>(source.SpinImageRows(v));
    FeatureMatrix pool;
    Eigen::Index at = 0;
    for (const auto v : views) {
        if (source.SpinImageRows(v) == 0) continue;
        const auto features = source.Get(v);
        const FeatureMatrix& spins = features.spin_images;
        if (spins.rows() != static_cast<Eigen::Index>(source.SpinImageRows(v))) {
            throw InvalidInput("pool: view " + std::to_string(v) + " has " +
                               std::to_string(spins.rows()) + " spin images, its source said " +
                               std::to_string(source.SpinImageRows(v)));
        }
        if (at == 0) {
            pool.resize(rows, spins.cols());
        } else if (spins.cols() != pool.cols()) {
            throw InvalidInput("pool: spin images of " + std::to_string(spins.cols()) + " and of " +
                               std::to_string(pool.cols()) + " bins");
        }
        pool.middleRows(at, spins.rows()) = spins;
        at += spins.rows();
    }
    return pool;
}

}  // namespace oe3d::evaluation
