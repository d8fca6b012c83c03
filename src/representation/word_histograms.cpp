#include "word_histograms.h"

#include <algorithm>
#include <utility>

#include "oe3d/dictionary/kmeans.h"

namespace oe3d::representation::detail {

std::uint64_t HashWords(std::span<const int> words, std::uint64_t salt) {
    std::uint64_t hash = 1469598103934665603ull ^ salt;
    for (int word : words) {
        hash ^= static_cast<std::uint32_t>(word);
        hash *= 1099511628211ull;
    }
    return hash;
}

std::vector<int> WordsOf(const FeatureMatrix& words, const FeatureMatrix& features, int threads) {
    if (features.rows() == 0) return {};
    return dictionary::NearestCentres(words, features, threads);
}

Vector TopicVectorHistogram(const FeatureMatrix& vectors, const FeatureMatrix& features) {
    const int topics = static_cast<int>(vectors.rows());
    if (features.rows() == 0) return Vector::Zero(topics);
    return dictionary::NormalisedHistogram(dictionary::NearestCentres(vectors, features, 1),
                                           topics);
}

Vector SoftHistogram(FeatureMatrixRef words, const FeatureMatrix& features, int neighbours) {
    const int k = static_cast<int>(words.rows());
    const int m = std::min(neighbours, k);
    const Vector word_norms = words.rowwise().squaredNorm();
    // Dim: (n, k); |x - c|^2 up to the row's constant |x|^2.
    const Eigen::MatrixXf cross = features * words.transpose();
    Vector histogram = Vector::Zero(k);
    std::vector<std::pair<float, int>> row(static_cast<std::size_t>(k));
    for (Eigen::Index r = 0; r < features.rows(); ++r) {
        for (int j = 0; j < k; ++j) row[j] = {word_norms[j] - 2.0f * cross(r, j), j};
        std::partial_sort(row.begin(), row.begin() + m, row.end());
        for (int j = 0; j < m; ++j) histogram[row[j].second] += 1.0f;
    }
    return histogram / histogram.sum();
}

}  // namespace oe3d::representation::detail
