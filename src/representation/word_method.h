// Private to oe3d::representation: the base of the methods over one shared dictionary (bow,
// lda, local-lda, generic, hybrid). It owns the shared dictionary (k-means of the pool), each
// instance's nearest shared words, the topic-model documents of the instances, the shared LDA
// (for the methods that learn shared topics), the stored representations and their lazy
// recomputation, and the layout of the saved state (tag OEHM) and caches (tag OEHC) that all
// five write. Each method file implements the hooks: what an instance and a target become,
// and the per-category models (local-lda's LDAs, hybrid's dictionaries).
//
// Lazy recomputation: a change of topics or of a category model only marks the affected
// stored representations dirty; the next Distances call (const, possibly on many threads)
// recomputes them once under cache_mutex_, as the paper recomputes representations from the
// stored spin images.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "oe3d/representation/method.h"
#include "oe3d/topics/lda.h"
#include "persistence.h"
#include "stored_representations.h"

namespace oe3d::representation::detail {

class WordMethod : public Method {
  protected:
    // `pool` null: an empty method for Load. `shared_topics`: the method learns one LDA over
    // every instance (lda, generic, hybrid with the generic half).
    WordMethod(const MethodParams& params, const FeatureMatrix* pool, bool shared_topics);

    // --- What each method defines.
    // The length of every stored representation (whole) and of category c's specific half.
    virtual Eigen::Index RepresentationSize() const = 0;
    virtual Eigen::Index SpecificSize(int /*category*/) const { return 0; }
    virtual bool HasSpecificHalf() const { return false; }
    // Stored instance i of category c (from instances()[c][i], words_of_[c][i], documents_).
    virtual Vector Represent(int category, int instance) const = 0;
    virtual Vector RepresentSpecific(int /*category*/, int /*instance*/) const { return {}; }
    // The target's description shared by every category (`words`: its spin images' nearest
    // shared words); empty when every category describes it its own way.
    virtual Vector DescribeShared(const features::ViewFeatures& target,
                                  const std::vector<int>& words) const = 0;
    // out[i] = distance from the target to stored instance i of category c; out is sized.
    virtual void CompareCategory(int category, const Vector& shared,
                                 const features::ViewFeatures& target,
                                 const std::vector<int>& words, std::vector<double>& out) const;
    // Per-category models: created (seeded by `stream`), taught (before the views' documents
    // are added; Earlier(category) holds the category's earlier instances), erased, re-swept
    // by UpdateTopics, saved after the category's documents and loaded (after ClearModels).
    virtual void NewCategoryModel(std::int64_t /*stream*/) {}
    virtual void LearnCategoryModel(int /*category*/,
                                    std::span<const features::ViewFeatures> /*views*/) {}
    virtual void EraseCategoryModel(int /*category*/) {}
    virtual void SweepCategoryModels() {}
    // True when SweepCategoryModels changes the models of other categories than the one that
    // learned (local-lda sweeps every category's topics at every change).
    virtual bool SweepsEveryCategoryModel() const { return false; }
    virtual void SaveCategoryModel(ByteWriter& /*out*/, int /*category*/) const {}
    virtual void LoadCategoryModel(ByteReader& /*in*/, int /*category*/) {}
    virtual void ClearModels() {}
    // The document of one new instance of `category` in its topic model; -1 without one.
    virtual topics::DocumentId AddDocument(int category, std::span<const int> words);
    // Under cache_mutex_: the models derived from the shared topics (after they changed) and
    // from the category models (for every category whose whole_dirty is set).
    virtual void RefreshSharedModels() const {}
    virtual void RefreshCategoryModels() const {}
    // The derived models in the caches (ModelCaches); Load recomputes them (ResetModels).
    virtual void SaveModels(ModelCaches& /*caches*/) const {}
    virtual void LoadModels(const ByteReader& /*in*/, ModelCaches /*caches*/,
                            std::size_t /*categories*/) {}
    virtual void ResetModels() {}
    // What computing the stored representations reads beside words_of_ and the models: the
    // instances' spin images (whole: generic's nearest topic vectors, local-lda's topic-vector
    // space; specific: hybrid's category dictionaries). A category whose representations must be
    // recomputed needs its features then (FeaturesNeededToAdd).
    virtual bool WholeReadsSpinImages() const { return false; }
    virtual bool SpecificReadsSpinImages() const { return false; }
    // True when a target is described as its stored instance is (DescribeShared(instance) ==
    // Represent, and for hybrid the specific half too), so stored instances compare with each
    // other from their stored representations (PairDistances) exactly as Distances would.
    virtual bool StoredIsDescription() const { return false; }
    // out[k] = d(i -> others[k]) within `category` from the stored representations (fresh); the
    // default compares the whole representations with params().distance, as CompareCategory
    // does.
    virtual void StoredDistancesFrom(int category, int i, std::span<const int> others,
                                     std::span<double> out) const;
    // True when recognition from clean caches never reads the shared LDA (generic, hybrid: the
    // topic vectors and most probable topics are cached): restored from the caches, the model
    // then stays encoded (raw_lda_) until a change needs it (EnsureTopicModel).
    virtual bool RecognizesWithoutTopicModel() const { return false; }

    // --- Shared with the method files.
    std::span<const features::ViewFeatures> Earlier(int category) const;
    topics::LdaParams LdaParamsFor(std::int64_t stream) const;

    int bins_ = 0;
    FeatureMatrix words_;  // Dim: (V, bins); the shared dictionary (k-means of the pool)
    // words_of_[c][i] Dim: (keypoints): each stored spin image's nearest shared word. Restored
    // from the caches, a category's words stay encoded (DecodeWords) until something reads them:
    // recognition from clean caches never does (3.2 MB of words at 10,000 bow instances).
    // Represent may read words_of_[c]: Refresh decodes every category it recomputes first.
    mutable std::vector<std::vector<std::vector<int>>> words_of_;
    std::vector<std::vector<topics::DocumentId>> documents_;  // -1 without a topic model
    std::vector<std::int64_t> streams_;  // per category: its creation number, seeds its models
    // Encoded while lda_raw_ (RecognizesWithoutTopicModel): EnsureTopicModel before using it.
    mutable std::optional<topics::Lda> shared_lda_;
    // Lazily recomputed under cache_mutex_ (Refresh).
    mutable StoredRepresentations stored_;

  private:
    void Learn(int category, std::span<const features::ViewFeatures> views) final;
    void Unlearn(int category) final;
    void Relearn() final;
    std::vector<std::vector<double>> Compare(const features::ViewFeatures& target) const final;
    void SaveState(ByteWriter& out) const final;
    void LoadState(ByteReader& in) final;
    void SaveDerived(ByteWriter& out) const final;
    bool LoadDerived(ByteReader& state, const CachesSource& caches,
                     std::span<const int> counts) final;
    bool Fits(const features::ViewFeatures& view) const final;
    std::vector<int> ReadsToLearn(int category) const final;
    bool ComparesStored() const final { return StoredIsDescription(); }
    bool LearnsLocally() const final { return !shared_topics_ && !SweepsEveryCategoryModel(); }
    void StoredPairDistances(int category, std::span<const std::pair<int, int>> pairs,
                             std::span<double> out) const final;

    // Reads SaveState's bytes for categories of counts[c] instances (not the words); with
    // `lazy_topics` (and RecognizesWithoutTopicModel) the shared LDA is kept encoded.
    void ReadState(ByteReader& in, std::span<const int> counts, bool lazy_topics);
    // Decodes and checks the shared LDA if it is still encoded (exclusive access, or under
    // cache_mutex_).
    void EnsureTopicModel() const;
    // Reads SaveDerived's bytes: every cache clean.
    void ReadCaches(ByteReader& in, std::span<const int> counts);
    // Recomputes every dirty stored representation (thread-safe for concurrent const callers).
    void Refresh() const;
    // Decodes category c's words from raw_words_ if they are still encoded (exclusive access, or
    // under cache_mutex_).
    void DecodeWords(int category) const;

    // Per category: 1 while words_of_[c] is empty and raw_words_[c] holds the words as SaveDerived
    // writes them (one PutArray<int32> per instance, checked when read).
    mutable std::vector<char> words_raw_;
    mutable std::vector<SharedBytes> raw_words_;
    // The shared LDA as SaveState wrote it (Lda::Save: the rest of the state), while lda_raw_.
    mutable bool lda_raw_ = false;
    mutable SharedBytes raw_lda_;
    std::string lda_what_;  // names the state in a decoding error

    const bool shared_topics_;
    std::int64_t categories_created_ = 0;  // seeds each new category's models
    mutable std::mutex cache_mutex_;
};

}  // namespace oe3d::representation::detail
