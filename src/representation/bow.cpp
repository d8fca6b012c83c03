// bow (Kasaei et al. 2018): an object is the normalised histogram of its spin images' nearest
// shared words. The dictionary never changes, so stored histograms are computed once.
#include "methods.h"
#include "oe3d/dictionary/kmeans.h"
#include "word_method.h"

namespace oe3d::representation::detail {
namespace {

class Bow final : public WordMethod {
  public:
    Bow(const MethodParams& params, const FeatureMatrix* pool)
        : WordMethod(params, pool, /*shared_topics=*/false) {}

  private:
    Eigen::Index RepresentationSize() const override { return params().shared_words; }
    bool StoredIsDescription() const override { return true; }
    Vector Represent(int category, int instance) const override {
        return dictionary::NormalisedHistogram(words_of_[category][instance],
                                               params().shared_words);
    }
    Vector DescribeShared(const features::ViewFeatures& /*target*/,
                          const std::vector<int>& words) const override {
        return dictionary::NormalisedHistogram(words, params().shared_words);
    }
};

}  // namespace

std::unique_ptr<Method> CreateBow(const MethodParams& params, const FeatureMatrix* pool) {
    return std::make_unique<Bow>(params, pool);
}

}  // namespace oe3d::representation::detail
