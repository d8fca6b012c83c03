// Private to oe3d::representation: the pieces of the methods' saved states and caches that
// more than one method writes.
#pragma once

#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/core/types.h"
#include "oe3d/representation/method.h"
#include "oe3d/topics/lda.h"
#include "stored_representations.h"

namespace oe3d::representation::detail {

// A list of vectors (Vector) or matrices (FeatureMatrix): its size, then each.
template <typename T>
void PutList(ByteWriter& out, const std::vector<T>& values) {
    out.Put<std::uint64_t>(values.size());
    for (const auto& value : values) {
        if constexpr (std::is_same_v<T, Vector>) {
            out.PutVector(value);
        } else {
            out.PutMatrix(value);
        }
    }
}

// A block's rows: zero padding to a multiple of 4 bytes (ByteWriter::PadTo), then the rows as
// PutList writes a list of vectors.
// In a content whose start is aligned every row's floats are then aligned where they lie, so that
// a restored memory views them in place (RowBlock::ViewOrCopy) instead of copying them.
// A block that views rows where a restored content holds them in this layout (each row's
// length before its floats: stride cols + 2) is held there, not copied (ByteWriter::PutShared).
inline void PutRows(ByteWriter& out, const RowBlock& block) {
    out.PadTo(alignof(float));
    out.Put<std::uint64_t>(block.rows());
    constexpr std::size_t kLength = sizeof(std::uint64_t) / sizeof(float);
    bool as_laid =
        block.owner() != nullptr && block.rows() > 0 && block.stride() == block.cols() + kLength;
    for (std::size_t i = 0; as_laid && i < block.rows(); ++i) {
        std::uint64_t length = 0;
        std::memcpy(&length, block.Row(i).data() - kLength, sizeof(length));
        as_laid = length == block.cols();
    }
    if (as_laid) {
        const auto* first = reinterpret_cast<const std::uint8_t*>(block.Row(0).data() - kLength);
        out.PutShared({first, block.rows() * block.stride() * sizeof(float)}, block.owner());
        return;
    }
    for (std::size_t i = 0; i < block.rows(); ++i) out.PutArray(block.Row(i));
}

template <typename T>
std::vector<T> GetList(ByteReader& in) {
    const auto count = in.Get<std::uint64_t>();
    std::vector<T> values;
    for (std::uint64_t i = 0; i < count; ++i) {
        if constexpr (std::is_same_v<T, Vector>) {
            values.push_back(in.GetVector());
        } else {
            values.push_back(in.GetMatrix());
        }
    }
    return values;
}

// The topic models' caches that close the methods-over-words cache (tag OEHC): the shared
// topic vectors (generic, hybrid), the shared most probable topic per word, and local-lda's
// per-category phi and topic vectors. A method writes empty ones for what it does not have.
struct ModelCaches {
    FeatureMatrix topic_vectors;                     // Dim: (K, bins)
    std::vector<int> most_probable;                  // Dim: (V)
    std::vector<FeatureMatrix> local_phi;            // per category. Dim: (K, V)
    std::vector<FeatureMatrix> local_topic_vectors;  // per category. Dim: (K, bins)
};
void PutModelCaches(ByteWriter& out, const ModelCaches& caches);
ModelCaches GetModelCaches(ByteReader& in);

// A loaded topic model must have the params' words, topics and iterations (a target's
// inference runs them) and hold `documents`; else in.Fail.
void CheckTopicModel(const ByteReader& in, const topics::Lda& lda, const MethodParams& params,
                     std::span<const topics::DocumentId> documents);

}  // namespace oe3d::representation::detail
