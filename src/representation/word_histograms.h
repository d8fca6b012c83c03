// Private to oe3d::representation: how the methods over shared words turn spin images and
// their words into normalised histograms.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "oe3d/core/types.h"

namespace oe3d::representation::detail {

inline std::span<const float> Span(const Vector& v) { return {v.data(), std::size_t(v.size())}; }
inline std::span<const float> Span(const FeatureMatrix& m) {
    return {m.data(), std::size_t(m.size())};
}

// FNV-1a over the word indices: the seed of a target's fold-in inference, so that Recognize is
// const and the same target always gets the same topic proportions.
std::uint64_t HashWords(std::span<const int> words, std::uint64_t salt);

// The nearest word of each row of `features` (empty for no rows). Dim: words (V, d),
// features (n, d) -> (n).
std::vector<int> WordsOf(const FeatureMatrix& words, const FeatureMatrix& features, int threads);

// Each spin image goes to its nearest topic vector. Dim: vectors (K, d), features (n, d) ->
// (K), zero when there are no features.
Vector TopicVectorHistogram(const FeatureMatrix& vectors, const FeatureMatrix& features);

// Each row of `features` votes 1 / m for each of its m nearest words (ties: lower index);
// normalised to sum to 1. Dim: words (k, d), features (n, d) -> (k).
Vector SoftHistogram(FeatureMatrixRef words, const FeatureMatrix& features, int neighbours);

}  // namespace oe3d::representation::detail
