// Where the evaluations read a view's features: one view at a time, so that a set too large to
// hold (250,000 views of the Washington RGB-D scale are 12 GB of features at restaurant20's
// 48 KB a view) is never in memory at once. The open-ended protocol asks a source for the views
// it teaches and asks, cross-validation for one category's training views at a time and then
// each test view, the shared dictionary's pool for its sample (StackSpinImages); what an agent
// is taught it keeps itself (learning::Agent copies what it learns), so a source holds nothing
// the agent holds.
//
// MemoryFeatureSource reads features held in memory (the caller's vector); CachedFeatureSource
// reads each view's entry of the feature cache (feature_cache.h: one file per view) when asked,
// holding per view only its file name, content hash and spin-image count.
//
// Threading: Get and SpinImageRows may be called from many threads at once.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "oe3d/core/types.h"
#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/features/features.h"

namespace oe3d::evaluation {

class FeatureSource {
  public:
    virtual ~FeatureSource() = default;
    // The number of views; views are 0..size()-1, in the labelled set's order.
    virtual std::size_t size() const = 0;
    // A copy of view `view`'s features (view < size()).
    virtual features::ViewFeatures Get(std::size_t view) const = 0;
    // The rows of view `view`'s spin images (its keypoints), without reading them.
    virtual std::size_t SpinImageRows(std::size_t view) const = 0;
};

// Over features the caller holds (and keeps alive while the source is used).
class MemoryFeatureSource final : public FeatureSource {
  public:
    explicit MemoryFeatureSource(std::span<const features::ViewFeatures> features)
        : features_(features) {}
    std::size_t size() const override { return features_.size(); }
    features::ViewFeatures Get(std::size_t view) const override { return features_[view]; }
    std::size_t SpinImageRows(std::size_t view) const override;

  private:
    std::span<const features::ViewFeatures> features_;
};

// Over the feature cache. The constructor makes sure every file has a usable entry: it reads
// each (and so checks it) or computes and stores it, as LoadFeatures does (VisitFeatures, with
// the same CacheStats and errors: an oe3d::Error of `compute` propagates), keeping none. Get
// reads the view's entry again; an entry that has become unusable since (removed, truncated,
// overwritten) is recomputed from the view's file and stored, unless the file's content changed
// since the constructor read it: IoError naming the file. InvalidArgument for an empty
// cache_dir (without a cache the features must be held: MemoryFeatureSource).
class CachedFeatureSource final : public FeatureSource {
  public:
    CachedFeatureSource(std::vector<std::filesystem::path> files,
                        const features::FeatureParams& params, std::filesystem::path cache_dir,
                        int threads, ComputeFeatures compute, CacheStats* stats = nullptr);

    std::size_t size() const override { return files_.size(); }
    features::ViewFeatures Get(std::size_t view) const override;
    std::size_t SpinImageRows(std::size_t view) const override { return rows_[view]; }

    // Entries Get found unusable and recomputed.
    int recomputed() const { return recomputed_.load(); }

  private:
    std::string Hash(std::size_t view) const;

    std::vector<std::filesystem::path> files_;
    FeatureCache cache_;
    ComputeFeatures compute_;
    std::vector<char> hashes_;  // 32 hex digits per view, ViewContentHash
    std::vector<std::uint32_t> rows_;
    mutable std::atomic<int> recomputed_{0};
};

// The spin images of `views` (indices into `source`) stacked in order, as
// representation::StackPool stacks them: views without keypoints skipped; InvalidInput when
// their widths differ. Dim: (sum of their SpinImageRows, bins). Reads one view at a time.
FeatureMatrix StackSpinImages(const FeatureSource& source, std::span<const std::size_t> views);

}  // namespace oe3d::evaluation
