// hybrid: the paper's method (Kasaei 2019, section III-C): [(1 - w) generic, w specific], w =
// specific_weight. The shared half is the generic histogram (topic_vectors.h), or with
// bow_shared_half the bag of shared words; the specific half of category c is the histogram of
// the spin images over c's own dictionary (dictionary::IncrementalKMeans: k-means of the views
// that create c, then updated by every later view). With chi-squared (homogeneous of degree 1
// and a sum over bins) the distance is (1 - w) chi2(shared halves) + w chi2(specific halves).
#include <algorithm>
#include <stdexcept>

#include "methods.h"
#include "oe3d/core/random.h"
#include "oe3d/dictionary/incremental_kmeans.h"
#include "oe3d/dictionary/kmeans.h"
#include "oe3d/representation/distance.h"
#include "topic_vectors.h"
#include "word_histograms.h"
#include "word_method.h"

namespace oe3d::representation::detail {
namespace {

std::vector<FeatureMatrix> SpinImagesOf(std::span<const features::ViewFeatures> views) {
    std::vector<FeatureMatrix> spins;
    spins.reserve(views.size());
    for (const auto& view : views) spins.push_back(view.spin_images);
    return spins;
}

class Hybrid final : public WordMethod {
  public:
    Hybrid(const MethodParams& params, const FeatureMatrix* pool)
        : WordMethod(params, pool, /*shared_topics=*/!params.bow_shared_half) {}

    int SpecificWordCount(int category) const {
        CheckCategory(name(), category, NumCategories());
        return dictionaries_[category].NumWords();
    }

  private:
    Eigen::Index RepresentationSize() const override {
        return params().bow_shared_half ? params().shared_words : params().topics;
    }
    Eigen::Index SpecificSize(int category) const override {
        return std::max(1, dictionaries_[category].NumWords());
    }
    bool HasSpecificHalf() const override { return true; }
    bool WholeReadsSpinImages() const override {
        return !params().bow_shared_half &&
               params().topic_assignment == TopicAssignment::kNearestTopicVector;
    }
    bool SpecificReadsSpinImages() const override { return true; }
    bool StoredIsDescription() const override { return true; }
    bool RecognizesWithoutTopicModel() const override { return true; }
    void StoredDistancesFrom(int category, int i, std::span<const int> others,
                             std::span<double> out) const override {
        thread_local std::vector<float> a;
        Concatenate(stored_.whole[category].Row(i), stored_.specific[category].Row(i), a);
        DistancesToStored(
            category, a, others.size(),
            [&](std::size_t k) { return static_cast<std::size_t>(others[k]); }, out);
    }

    Vector Shared(const FeatureMatrix& features, const std::vector<int>& words) const {
        if (params().bow_shared_half) {
            return dictionary::NormalisedHistogram(words, params().shared_words);
        }
        return topics_.Histogram(features, words, params());
    }
    Vector Represent(int category, int instance) const override {
        return Shared(instances()[category][instance].spin_images, words_of_[category][instance]);
    }
    Vector RepresentSpecific(int category, int instance) const override {
        return Specific(category, instances()[category][instance].spin_images);
    }
    Vector DescribeShared(const features::ViewFeatures& target,
                          const std::vector<int>& words) const override {
        return Shared(target.spin_images, words);
    }

    // With specific_neighbours m > 1 each spin image votes 1 / m for its m nearest words.
    Vector Specific(int category, const FeatureMatrix& features) const {
        const auto& dictionary = dictionaries_[category];
        if (dictionary.empty() || features.rows() == 0) {
            return Vector::Zero(std::max(1, dictionary.NumWords()));
        }
        if (params().specific_neighbours <= 1) {
            return dictionary::WordHistogram(dictionary.words(), features);
        }
        return SoftHistogram(dictionary.words(), features, params().specific_neighbours);
    }

    void CompareCategory(int category, const Vector& shared, const features::ViewFeatures& target,
                         const std::vector<int>& /*words*/,
                         std::vector<double>& out) const override {
        const Vector own = Specific(category, target.spin_images);
        std::vector<float> a;
        Concatenate(Span(shared), Span(own), a);
        DistancesToStored(
            category, a, out.size(), [](std::size_t k) { return k; }, out);
    }

    // out[k] = distance from `a` (concatenated) to stored instance instance(k) of `category`:
    // the instances concatenated one after another, then compared at once (HistogramDistances).
    template <typename Instance>
    void DistancesToStored(int category, std::span<const float> a, std::size_t count,
                           const Instance& instance, std::span<double> out) const {
        const std::size_t width = a.size();
        thread_local std::vector<float> all;
        thread_local std::vector<std::span<const float>> rows;
        all.resize(count * width);
        rows.resize(count);
        for (std::size_t k = 0; k < count; ++k) {
            const auto whole = stored_.whole[category].Row(instance(k));
            const auto specific = stored_.specific[category].Row(instance(k));
            if (whole.size() + specific.size() != width) {
                throw std::logic_error("hybrid: a stored representation of another width");
            }
            ConcatenateInto(whole, specific, all.data() + k * width);
            rows[k] = {all.data() + k * width, width};
        }
        HistogramDistances(params().distance, a, rows, out);
    }

    // [(1 - w) shared, w specific], w = specific_weight.
    void Concatenate(std::span<const float> shared, std::span<const float> specific,
                     std::vector<float>& out) const {
        out.resize(shared.size() + specific.size());
        ConcatenateInto(shared, specific, out.data());
    }
    // The same into out[0, shared.size() + specific.size()).
    void ConcatenateInto(std::span<const float> shared, std::span<const float> specific,
                         float* out) const {
        const auto w = static_cast<float>(params().specific_weight);
        for (std::size_t j = 0; j < shared.size(); ++j) out[j] = (1.0f - w) * shared[j];
        for (std::size_t j = 0; j < specific.size(); ++j) out[shared.size() + j] = w * specific[j];
    }

    void NewCategoryModel(std::int64_t stream) override {
        dictionary::IncrementalKMeansParams kmeans;
        kmeans.max_words = params().specific_words;
        kmeans.rule = params().dictionary_update;
        kmeans.recluster_features = params().recluster_features;
        kmeans.max_iterations = params().kmeans_iterations;
        kmeans.seed = Rng(params().seed ^ 0x9e3779b97f4a7c15ull)
                          .Fork(static_cast<std::uint64_t>(stream))
                          .Next();
        kmeans.threads = params().threads;
        dictionaries_.emplace_back(kmeans);
    }
    void LearnCategoryModel(int category, std::span<const features::ViewFeatures> views) override {
        auto& dictionary = dictionaries_[category];
        const std::vector<FeatureMatrix> added = SpinImagesOf(views);
        std::int64_t added_rows = 0;
        for (const auto& view : added) added_rows += view.rows();
        // Copies of the earlier views' spin images only for a rule that reads them.
        const std::vector<FeatureMatrix> earlier = dictionary.ReadsEarlier(added_rows)
                                                       ? SpinImagesOf(Earlier(category))
                                                       : std::vector<FeatureMatrix>{};
        if (dictionary.empty()) {
            std::vector<FeatureMatrix> all(earlier);
            all.insert(all.end(), added.begin(), added.end());
            std::size_t rows = 0;
            for (const auto& view : all) rows += static_cast<std::size_t>(view.rows());
            if (rows > 0) dictionary.Create(all);
        } else {
            dictionary.Update(earlier, added);
        }
        stored_.specific_dirty[category] = 1;
    }
    void EraseCategoryModel(int category) override {
        dictionaries_.erase(dictionaries_.begin() + category);
    }
    void SaveCategoryModel(ByteWriter& out, int category) const override {
        dictionaries_[category].Save(out);
    }
    void LoadCategoryModel(ByteReader& in, int category) override {
        dictionaries_.push_back(dictionary::IncrementalKMeans::Load(in));
        const auto& dictionary = dictionaries_.back();
        if (!dictionary.empty() && dictionary.words().cols() != bins_) {
            in.Fail("category " + std::to_string(category) + ": dictionary width mismatch");
        }
    }
    void ClearModels() override { dictionaries_.clear(); }

    // The generic half's models: the shared LDA exists unless bow_shared_half (it may still be
    // encoded when the caches are saved or loaded: RecognizesWithoutTopicModel).
    void RefreshSharedModels() const override {
        if (!params().bow_shared_half) topics_.Refresh(*shared_lda_, words_);
    }
    void SaveModels(ModelCaches& caches) const override {
        if (!params().bow_shared_half) topics_.Save(caches);
    }
    void LoadModels(const ByteReader& in, ModelCaches caches, std::size_t) override {
        if (!params().bow_shared_half) topics_.Load(in, caches, params(), bins_);
    }

    std::vector<dictionary::IncrementalKMeans> dictionaries_;  // per category
    mutable TopicVectorModel topics_;  // the generic half (under the cache lock)
};

}  // namespace

int SpecificWords(const Method& method, int category) {
    const auto* hybrid = dynamic_cast<const Hybrid*>(&method);
    return hybrid == nullptr ? -1 : hybrid->SpecificWordCount(category);
}

std::unique_ptr<Method> CreateHybrid(const MethodParams& params, const FeatureMatrix* pool) {
    return std::make_unique<Hybrid>(params, pool);
}

}  // namespace oe3d::representation::detail
