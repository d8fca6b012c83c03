// lda: open-ended LDA (Blei et al. 2003's smoothed LDA, made incremental as topics::Lda): one
// shared model, each stored view one document. A stored instance is the theta of the chain; a
// target is described by fold-in inference seeded by seed ^ hash(its words), so the same target
// always gets the same proportions. Rejuvenation moves every document, so every stored
// representation is recomputed after every change.
#include "methods.h"
#include "oe3d/core/random.h"
#include "word_histograms.h"
#include "word_method.h"

namespace oe3d::representation::detail {
namespace {

class OpenEndedLda final : public WordMethod {
  public:
    OpenEndedLda(const MethodParams& params, const FeatureMatrix* pool)
        : WordMethod(params, pool, /*shared_topics=*/true) {}

  private:
    Eigen::Index RepresentationSize() const override { return params().topics; }
    Vector Represent(int category, int instance) const override {
        return shared_lda_->Theta(documents_[category][instance]);
    }
    Vector DescribeShared(const features::ViewFeatures& /*target*/,
                          const std::vector<int>& words) const override {
        Rng rng(HashWords(words, params().seed));
        return shared_lda_->Infer(words, rng);
    }
};

}  // namespace

std::unique_ptr<Method> CreateLda(const MethodParams& params, const FeatureMatrix* pool) {
    return std::make_unique<OpenEndedLda>(params, pool);
}

}  // namespace oe3d::representation::detail
