// generic: the paper's generic representation (Kasaei 2019, section III-B): the topics of one
// shared incremental LDA (Canini et al. 2009) turned into topic vectors (topic_vectors.h); an
// object is the K-bin histogram of its spin images' nearest topic vectors. Every stored
// representation is recomputed after every change of topics.
#include "methods.h"
#include "topic_vectors.h"
#include "word_method.h"

namespace oe3d::representation::detail {
namespace {

class Generic final : public WordMethod {
  public:
    Generic(const MethodParams& params, const FeatureMatrix* pool)
        : WordMethod(params, pool, /*shared_topics=*/true) {}

  private:
    Eigen::Index RepresentationSize() const override { return params().topics; }
    bool WholeReadsSpinImages() const override {
        return params().topic_assignment == TopicAssignment::kNearestTopicVector;
    }
    bool StoredIsDescription() const override { return true; }
    bool RecognizesWithoutTopicModel() const override { return true; }
    Vector Represent(int category, int instance) const override {
        return topics_.Histogram(instances()[category][instance].spin_images,
                                 words_of_[category][instance], params());
    }
    Vector DescribeShared(const features::ViewFeatures& target,
                          const std::vector<int>& words) const override {
        return topics_.Histogram(target.spin_images, words, params());
    }
    void RefreshSharedModels() const override { topics_.Refresh(*shared_lda_, words_); }
    void SaveModels(ModelCaches& caches) const override { topics_.Save(caches); }
    void LoadModels(const ByteReader& in, ModelCaches caches, std::size_t) override {
        topics_.Load(in, caches, params(), bins_);
    }

    mutable TopicVectorModel topics_;  // under the cache lock (RefreshSharedModels)
};

}  // namespace

std::unique_ptr<Method> CreateGeneric(const MethodParams& params, const FeatureMatrix* pool) {
    return std::make_unique<Generic>(params, pool);
}

}  // namespace oe3d::representation::detail
