#include "topic_vectors.h"

#include "oe3d/dictionary/kmeans.h"
#include "word_histograms.h"

namespace oe3d::representation::detail {

void TopicVectorModel::Refresh(const topics::Lda& lda, const FeatureMatrix& words) {
    const FeatureMatrix phi = lda.Phi();
    vectors = topics::TopicVectors(phi, words);
    most_probable = lda.MostProbableTopic();
}

Vector TopicVectorModel::Histogram(const FeatureMatrix& features, const std::vector<int>& words,
                                   const MethodParams& params) const {
    if (features.rows() > 0 && params.topic_assignment == TopicAssignment::kMostProbableTopic) {
        std::vector<int> topic(words.size());
        for (std::size_t t = 0; t < words.size(); ++t) topic[t] = most_probable[words[t]];
        return dictionary::NormalisedHistogram(topic, params.topics);
    }
    return TopicVectorHistogram(vectors, features);
}

void TopicVectorModel::Save(ModelCaches& caches) const {
    caches.topic_vectors = vectors;
    caches.most_probable = most_probable;
}

void TopicVectorModel::Load(const ByteReader& in, ModelCaches& caches, const MethodParams& params,
                            int bins) {
    vectors = std::move(caches.topic_vectors);
    most_probable = std::move(caches.most_probable);
    if (vectors.rows() != params.topics || vectors.cols() != bins || !vectors.allFinite() ||
        most_probable.size() != static_cast<std::size_t>(params.shared_words)) {
        in.Fail("topic vectors do not match the parameters");
    }
}

}  // namespace oe3d::representation::detail
