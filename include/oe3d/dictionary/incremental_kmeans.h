// A category-specific dictionary (Kasaei, IROS 2019, section III-C): learned by k-means on the
// spin images of the views that first teach a category, then updated by each later view of
// that category with an incremental k-means (Chakraborty and Nagwani, 2011).
//
// Four update rules:
//   kRecluster   re-run Lloyd on all of the category's features so far, initialised from the
//                current words; when the category now has more features than words and the
//                dictionary is smaller than max_words, first grow it with k-means++ additions
//                (D^2 sampling against the current words) up to min(max_words, features);
//                params.restarts fresh k-means++ runs compete with the warm start.
//   kSequential  MacQueen (1967): each new feature, in row order, moves its nearest word
//                towards itself by 1/count, count = features the word has absorbed so far;
//                while the dictionary is smaller than max_words a new feature becomes a new
//                word instead (so early small categories grow to max_words).
//   kSummary     Lloyd, initialised from the current words, on a summary of the category: each
//                word stands for the features it has absorbed (a point of weight count), and
//                the new features are points of weight 1 (streaming k-means: Guha et al.,
//                "Clustering data streams", FOCS 2000). While the dictionary is smaller than
//                max_words it first grows by k-means++ additions from the new features, as
//                kRecluster does. Its cost is (words + new features) x words x d per
//                iteration whatever the category's size, and it reads only `added`.
//   kBounded     kRecluster while the category has at most recluster_features features (the
//                new view's included), kSummary beyond: the same words as kRecluster for
//                small categories, and a cost per update that stops growing with the category.
//
// Every random choice uses the generator the object owns (seeded from params.seed, saved with
// the state), so the same sequence of calls gives the same words bit for bit.
//
// Threading: const members may be called from many threads; Update/Create must not overlap
// any other call.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/core/random.h"
#include "oe3d/core/types.h"

namespace oe3d::dictionary {

// How a category dictionary takes in a new view's features (saved as 0, 1, 2, 3).
enum class UpdateRule {
    kRecluster,   // re-run k-means on all of the category's features, seeded by the old words
    kSequential,  // MacQueen's sequential k-means update with the new view's features
    kSummary,     // k-means of the words (weighted by their counts) and the new view's features
    kBounded,     // kRecluster up to recluster_features features in the category, kSummary beyond
};

struct IncrementalKMeansParams {
    int max_words = 70;  // V^c (the paper's default)
    UpdateRule rule = UpdateRule::kRecluster;
    int max_iterations = 100;  // Lloyd iterations per (re)clustering
    double tolerance = 1e-4;   // as KMeansParams::tolerance
    // kRecluster: fresh k-means++ runs also tried at each re-clustering; the lowest objective
    // wins (ties: the warm start). A warm start alone can stay in the local optimum of the
    // first views when later views show new parts of the feature space (see the tests);
    // 0 = warm start only, as the paper describes (the default).
    int restarts = 0;
    std::uint64_t seed = 1;
    int threads = 1;  // assignment step; 0 = every core; results do not depend on it
    // kBounded: the most features a category may have for an update to re-cluster them all.
    std::int64_t recluster_features = 4000;

    // Throws InvalidArgument naming the field when a value cannot work.
    void Validate() const;
};

class IncrementalKMeans {
  public:
    // An empty dictionary (no words until Create or the first Update).
    explicit IncrementalKMeans(const IncrementalKMeansParams& params = {});

    // Learns the dictionary from the views that first teach the category: k-means with
    // k = min(max_words, total rows). Dim: views[i] is (keypoints, d). Throws InvalidInput when
    // the views have no rows at all or their widths differ, InvalidArgument if already created.
    void Create(std::span<const FeatureMatrix> views);

    // Updates the dictionary with the views in `added`. `earlier` is every view of the category
    // already given (to Create or earlier Updates), in the same order; kRecluster re-clusters
    // earlier + added, kSequential and kSummary read only `added` (kBounded: as the rule it
    // applies). Calls Create(earlier + added) when the dictionary is still empty. Views with no
    // rows are allowed (nothing changes for them).
    void Update(std::span<const FeatureMatrix> earlier, std::span<const FeatureMatrix> added);

    // Whether an Update that adds `added_rows` features reads `earlier` (when it does not,
    // callers may pass an empty span). kBounded decides by the features the dictionary has
    // absorbed (the sum of counts()), which are the earlier views' when calls are consistent.
    bool ReadsEarlier(std::int64_t added_rows) const;

    bool empty() const { return words().rows() == 0; }
    int NumWords() const { return static_cast<int>(words().rows()); }
    // Dim: (NumWords(), d); row j is word j.
    Eigen::Map<const FeatureMatrix> words() const {
        return view_ != nullptr
                   ? Eigen::Map<const FeatureMatrix>(view_, view_rows_, view_cols_)
                   : Eigen::Map<const FeatureMatrix>(words_.data(), words_.rows(), words_.cols());
    }
    // Dim: (NumWords()); features each word has absorbed (cluster sizes after a re-clustering).
    const std::vector<std::int64_t>& counts() const { return counts_; }
    const IncrementalKMeansParams& params() const { return params_; }

    // Exact state (params, words, counts, generator), tag "OEIK", version 1 (version 2, which
    // adds recluster_features, for kBounded only).
    void Save(ByteWriter& out) const;
    // Throws FormatError for another tag, a newer version or inconsistent contents. The words
    // stay where they lie in `in` when its owner keeps them alive and they are aligned (a
    // memory's 100 category dictionaries are not copied to recognize); the first Update copies
    // them.
    static IncrementalKMeans Load(ByteReader& in);

  private:
    // Copies viewed words into words_ (before a change).
    void OwnWords();
    std::int64_t Absorbed() const;
    void Recluster(std::span<const FeatureMatrix> earlier, std::span<const FeatureMatrix> added);
    void Sequential(std::span<const FeatureMatrix> added);
    void Summary(std::span<const FeatureMatrix> added);

    IncrementalKMeansParams params_;
    FeatureMatrix words_;  // empty while the words are viewed
    // Viewed words (Load): view_rows_ x view_cols_ floats at view_, kept alive by view_owner_.
    const float* view_ = nullptr;
    Eigen::Index view_rows_ = 0;
    Eigen::Index view_cols_ = 0;
    std::shared_ptr<const void> view_owner_;
    std::vector<std::int64_t> counts_;
    Rng rng_;
};

}  // namespace oe3d::dictionary
