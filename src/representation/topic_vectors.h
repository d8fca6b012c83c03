// Private to oe3d::representation: the paper's generic representation (Kasaei 2019, eq. 2),
// shared by generic and hybrid: the shared topics turned into spin-image-like vectors
// z_k = sum_w phi[k][w] word_w, and an object as the histogram of its spin images' nearest z_k
// (or, topic_assignment = most-probable, of argmax_k phi of each spin image's word).
#pragma once

#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/representation/method.h"
#include "oe3d/topics/lda.h"
#include "persistence.h"

namespace oe3d::representation::detail {

struct TopicVectorModel {
    FeatureMatrix vectors;           // Dim: (K, bins)
    std::vector<int> most_probable;  // Dim: (V)

    // From the shared LDA's current topics and the shared dictionary (Dim: words (V, bins)).
    void Refresh(const topics::Lda& lda, const FeatureMatrix& words);
    // The K-bin histogram of `features` (Dim: (n, bins)), whose nearest shared words are `words`.
    Vector Histogram(const FeatureMatrix& features, const std::vector<int>& words,
                     const MethodParams& params) const;
    void Save(ModelCaches& caches) const;
    // Takes the caches' topic vectors; in.Fail unless they fit params and `bins`.
    void Load(const ByteReader& in, ModelCaches& caches, const MethodParams& params, int bins);
};

}  // namespace oe3d::representation::detail
