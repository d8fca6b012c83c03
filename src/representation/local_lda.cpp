// local-lda (Kasaei et al. 2016): one LDA per category, learned only from its views, over the
// shared words. A target compared with category c is described by c's own model, in
// params.local_space (method.h, LocalLdaSpace; docs/methods.md says why the default is not the
// 2016 paper's). Category c's stored representations are recomputed when c changes.
#include "methods.h"
#include "oe3d/core/random.h"
#include "oe3d/representation/distance.h"
#include "word_histograms.h"
#include "word_method.h"

namespace oe3d::representation::detail {
namespace {

class LocalLda final : public WordMethod {
  public:
    LocalLda(const MethodParams& params, const FeatureMatrix* pool)
        : WordMethod(params, pool, /*shared_topics=*/false) {}

  private:
    Eigen::Index RepresentationSize() const override {
        return params().local_space == LocalLdaSpace::kWords ? params().shared_words
                                                             : params().topics;
    }

    bool WholeReadsSpinImages() const override {
        return params().local_space == LocalLdaSpace::kTopicVectors;
    }
    // Stored instance i of category c, described as Target describes a target.
    Vector Represent(int c, int i) const override {
        if (params().local_space == LocalLdaSpace::kTopicVectors) {
            return TopicHistogram(c, instances()[c][i].spin_images);
        }
        const Vector theta = models_[c].Theta(documents_[c][i]);
        if (params().local_space == LocalLdaSpace::kProportions) return theta;
        return phi_[c].transpose() * theta;
    }
    // Every category describes the target its own way (Target).
    Vector DescribeShared(const features::ViewFeatures& /*target*/,
                          const std::vector<int>& /*words*/) const override {
        return {};
    }
    // The target as category c's own topic model describes it.
    Vector Target(int c, const FeatureMatrix& features, const std::vector<int>& words) const {
        if (params().local_space == LocalLdaSpace::kTopicVectors) {
            return TopicHistogram(c, features);
        }
        Rng rng(HashWords(words, params().seed + static_cast<std::uint64_t>(streams_[c])));
        const Vector theta = models_[c].Infer(words, rng);
        if (params().local_space == LocalLdaSpace::kProportions) return theta;
        return phi_[c].transpose() * theta;
    }
    void CompareCategory(int category, const Vector& /*shared*/,
                         const features::ViewFeatures& target, const std::vector<int>& words,
                         std::vector<double>& out) const override {
        const Vector own = Target(category, target.spin_images, words);
        for (std::size_t i = 0; i < out.size(); ++i) {
            out[i] =
                HistogramDistance(params().distance, Span(own), stored_.whole[category].Row(i));
        }
    }

    // topic-vectors: histogram of `features` over category c's topic vectors; with
    // specific_neighbours m > 1 each spin image votes 1 / m for its m nearest, as in hybrid.
    Vector TopicHistogram(int c, const FeatureMatrix& features) const {
        if (params().specific_neighbours <= 1 || features.rows() == 0) {
            return TopicVectorHistogram(topic_vectors_[c], features);
        }
        return SoftHistogram(topic_vectors_[c], features, params().specific_neighbours);
    }

    void NewCategoryModel(std::int64_t stream) override {
        models_.emplace_back(LdaParamsFor(stream));
    }
    topics::DocumentId AddDocument(int category, std::span<const int> words) override {
        return models_[category].AddDocument(words);
    }
    void EraseCategoryModel(int category) override {
        models_.erase(models_.begin() + category);
        const auto cached = static_cast<std::size_t>(category);
        if (phi_.size() > cached) phi_.erase(phi_.begin() + category);
        if (topic_vectors_.size() > cached) topic_vectors_.erase(topic_vectors_.begin() + category);
    }
    bool SweepsEveryCategoryModel() const override { return true; }
    void SweepCategoryModels() override {
        for (std::size_t c = 0; c < models_.size(); ++c) {
            models_[c].Sweep(params().gibbs_iterations);
            stored_.whole_dirty[c] = 1;
        }
    }
    void SaveCategoryModel(ByteWriter& out, int category) const override {
        models_[category].Save(out);
    }
    void LoadCategoryModel(ByteReader& in, int category) override {
        models_.push_back(topics::Lda::Load(in));
        CheckTopicModel(in, models_.back(), params(), documents_[category]);
    }
    void ClearModels() override { models_.clear(); }

    void RefreshCategoryModels() const override {
        const std::size_t categories = models_.size();
        phi_.resize(categories);
        topic_vectors_.resize(categories);
        for (std::size_t c = 0; c < categories; ++c) {
            if (!stored_.whole_dirty[c]) continue;
            phi_[c] = models_[c].Phi();
            if (params().local_space == LocalLdaSpace::kTopicVectors) {
                topic_vectors_[c] = topics::TopicVectors(phi_[c], words_);
            }
        }
    }
    void SaveModels(ModelCaches& caches) const override {
        caches.local_phi = phi_;
        caches.local_topic_vectors = topic_vectors_;
    }
    void LoadModels(const ByteReader& in, ModelCaches caches, std::size_t categories) override {
        phi_ = std::move(caches.local_phi);
        topic_vectors_ = std::move(caches.local_topic_vectors);
        if (phi_.size() != categories || topic_vectors_.size() != categories) {
            in.Fail("caches of other categories");
        }
        const bool vectors = params().local_space == LocalLdaSpace::kTopicVectors;
        for (std::size_t c = 0; c < categories; ++c) {
            const FeatureMatrix& phi = phi_[c];
            const FeatureMatrix& z = topic_vectors_[c];
            if (phi.rows() != params().topics || phi.cols() != params().shared_words ||
                !BinsInUnitRange(Span(phi)) ||
                (vectors && (z.rows() != params().topics || z.cols() != bins_)) || !z.allFinite()) {
                in.Fail("category " + std::to_string(c) + ": topics do not match the parameters");
            }
        }
    }
    void ResetModels() override {
        phi_.clear();
        topic_vectors_.clear();
    }

    std::vector<topics::Lda> models_;  // per category
    // Under the cache lock (RefreshCategoryModels), per category.
    mutable std::vector<FeatureMatrix> phi_;            // Dim: (K, V)
    mutable std::vector<FeatureMatrix> topic_vectors_;  // Dim: (K, bins)
};

}  // namespace

std::unique_ptr<Method> CreateLocalLda(const MethodParams& params, const FeatureMatrix* pool) {
    return std::make_unique<LocalLda>(params, pool);
}

}  // namespace oe3d::representation::detail
