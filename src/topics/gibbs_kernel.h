// The per-token step of the collapsed Gibbs sampler (private to the topics module).
//
// Given the counts of the token's document and word (the token itself removed) and
// 1 / (n[k] + V beta), draws topic k with probability proportional to
//   p[k] = ((n[d][k] + alpha) * (n[w][k] + beta)) * inv[k].
// The arithmetic is defined lane by lane so that a SIMD path and a scalar path give the same
// bits: topics are processed in blocks of 16; each block is scanned with four Hillis-Steele
// steps (lane i += lane i - s for s = 1, 2, 4, 8), each block's running offset is the previous
// offset plus the previous block's last lane, and the topic is the first k whose cumulative
// value exceeds u * total (u uniform in [0, 1)). Padding lanes must have inv[k] = 0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "oe3d/core/random.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace oe3d::topics::internal {

inline constexpr int kLanes = 16;

// The target of the draw: u * total, rounded once to float.
inline float DrawTarget(double u, float total) {
    return static_cast<float>(u * static_cast<double>(total));
}

// Scalar reference. `cumulative` is scratch of `padded` floats.
inline int SampleTopicScalar(const std::int32_t* doc, const std::int32_t* word, const float* inv,
                             int padded, int topics, float alpha, float beta, double u,
                             float* cumulative) {
    float offset = 0.0f;
    for (int b = 0; b < padded; b += kLanes) {
        float x[kLanes];
        for (int i = 0; i < kLanes; ++i) {
            const float a = static_cast<float>(doc[b + i]) + alpha;
            const float w = static_cast<float>(word[b + i]) + beta;
            x[i] = (a * w) * inv[b + i];
        }
        for (int s = 1; s < kLanes; s *= 2) {
            float y[kLanes];
            for (int i = 0; i < kLanes; ++i) y[i] = i >= s ? x[i] + x[i - s] : x[i];
            for (int i = 0; i < kLanes; ++i) x[i] = y[i];
        }
        for (int i = 0; i < kLanes; ++i) cumulative[b + i] = offset + x[i];
        offset = offset + x[kLanes - 1];
    }
    const float target = DrawTarget(u, offset);
    for (int k = 0; k < padded; ++k) {
        if (cumulative[k] > target) return k < topics ? k : topics - 1;
    }
    return topics - 1;  // u * total rounded up to the total itself
}

#if defined(__AVX512F__)
inline int SampleTopicAvx512(const std::int32_t* doc, const std::int32_t* word, const float* inv,
                             int padded, int topics, float alpha, float beta, double u,
                             float* cumulative) {
    const __m512 alpha_v = _mm512_set1_ps(alpha);
    const __m512 beta_v = _mm512_set1_ps(beta);
    const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m512i last = _mm512_set1_epi32(kLanes - 1);
    // Shift s: lane i reads lane i - s; lanes below s keep their value.
    const __m512i shift1 = _mm512_sub_epi32(lane, _mm512_set1_epi32(1));
    const __m512i shift2 = _mm512_sub_epi32(lane, _mm512_set1_epi32(2));
    const __m512i shift4 = _mm512_sub_epi32(lane, _mm512_set1_epi32(4));
    const __m512i shift8 = _mm512_sub_epi32(lane, _mm512_set1_epi32(8));
    constexpr __mmask16 kFrom1 = 0xFFFE, kFrom2 = 0xFFFC, kFrom4 = 0xFFF0, kFrom8 = 0xFF00;
    __m512 offset = _mm512_setzero_ps();
    for (int b = 0; b < padded; b += kLanes) {
        const __m512 a = _mm512_add_ps(
            _mm512_cvtepi32_ps(_mm512_loadu_si512(static_cast<const void*>(doc + b))), alpha_v);
        const __m512 w = _mm512_add_ps(
            _mm512_cvtepi32_ps(_mm512_loadu_si512(static_cast<const void*>(word + b))), beta_v);
        __m512 x = _mm512_mul_ps(_mm512_mul_ps(a, w), _mm512_loadu_ps(inv + b));
        x = _mm512_mask_add_ps(x, kFrom1, x, _mm512_permutexvar_ps(shift1, x));
        x = _mm512_mask_add_ps(x, kFrom2, x, _mm512_permutexvar_ps(shift2, x));
        x = _mm512_mask_add_ps(x, kFrom4, x, _mm512_permutexvar_ps(shift4, x));
        x = _mm512_mask_add_ps(x, kFrom8, x, _mm512_permutexvar_ps(shift8, x));
        _mm512_storeu_ps(cumulative + b, _mm512_add_ps(offset, x));
        offset = _mm512_add_ps(offset, _mm512_permutexvar_ps(last, x));
    }
    const float total = _mm512_cvtss_f32(offset);
    const __m512 target = _mm512_set1_ps(DrawTarget(u, total));
    for (int b = 0; b < padded; b += kLanes) {
        const __mmask16 above =
            _mm512_cmp_ps_mask(_mm512_loadu_ps(cumulative + b), target, _CMP_GT_OQ);
        if (above != 0) {
            const int k = b + __builtin_ctz(static_cast<unsigned>(above));
            return k < topics ? k : topics - 1;
        }
    }
    return topics - 1;
}
#endif

// The kernel the library uses: AVX-512 when compiled for it, else the scalar reference.
inline int SampleTopic(const std::int32_t* doc, const std::int32_t* word, const float* inv,
                       int padded, int topics, float alpha, float beta, double u,
                       float* cumulative) {
#if defined(__AVX512F__)
    return SampleTopicAvx512(doc, word, inv, padded, topics, alpha, beta, u, cumulative);
#else
    return SampleTopicScalar(doc, word, inv, padded, topics, alpha, beta, u, cumulative);
#endif
}

// The model's global counts, as the sweep functions update them.
struct GlobalCounts {
    std::int32_t* word_topic;  // n[w][k]. Dim: (words, padded)
    std::int32_t* topic;       // n[k]. Dim: (padded)
    float* inv;                // 1 / (n[k] + V beta), 0 in padding. Dim: (padded)
    // inverse_table[c] = InverseCount(c, v_beta) for every count c a topic can reach (0 up to
    // the number of tokens): a load instead of a division on the sampler's dependency chain.
    const float* inverse_table;
    int padded;
    int topics;
    float alpha;
    float beta;
    float v_beta;
};

inline float InverseCount(std::int32_t count, float v_beta) {
    return 1.0f / (static_cast<float>(count) + v_beta);
}

// `passes` Gibbs passes over the tokens of one document (a token with topic -1 is not yet
// counted and is only added), in token order, with the document's counts `doc` (Dim:
// (padded)). One uniform draw per token from `rng`. Reference implementation.
inline void SweepDocumentScalar(const GlobalCounts& g, std::int32_t* doc, const std::int32_t* words,
                                std::int32_t* topics, std::size_t n, int passes, Rng& rng,
                                float* scratch) {
    const auto padded = static_cast<std::size_t>(g.padded);
    for (int pass = 0; pass < passes; ++pass) {
        for (std::size_t t = 0; t < n; ++t) {
            std::int32_t* word = g.word_topic + static_cast<std::size_t>(words[t]) * padded;
            const int old = topics[t];
            if (old >= 0) {
                --doc[old];
                --word[old];
                --g.topic[old];
                g.inv[old] = InverseCount(g.topic[old], g.v_beta);
            }
            const int k = SampleTopic(doc, word, g.inv, g.padded, g.topics, g.alpha, g.beta,
                                      rng.Uniform(), scratch);
            topics[t] = k;
            ++doc[k];
            ++word[k];
            ++g.topic[k];
            g.inv[k] = InverseCount(g.topic[k], g.v_beta);
        }
    }
}

#if defined(__AVX512F__)
// As SweepDocumentScalar, with the document's counts and 1 / (n[k] + V beta) held in
// registers for the whole document (kBlocks blocks of 16 topics): the same float operations
// in the same order, so the same bits. Only the word's row of n[w][k] is read per token.
// Lanes shifted up by kShift with zeros below: x + shifted is the Hillis-Steele step, and
// x + 0 = x exactly for the non-negative values here, as the scalar reference leaves those lanes.
template <int kShift>
inline __m512 ScanStep(__m512 x, __m512i zero) {
    const __m512i shifted = _mm512_alignr_epi32(_mm512_castps_si512(x), zero, kLanes - kShift);
    return _mm512_add_ps(x, _mm512_castsi512_ps(shifted));
}

template <int kBlocks>
void SweepDocumentAvx512(const GlobalCounts& g, std::int32_t* doc, const std::int32_t* words,
                         std::int32_t* topics, std::size_t n, int passes, Rng& rng) {
    // Locals, so that stores through the count pointers cannot alias them.
    std::int32_t* const word_topic = g.word_topic;
    std::int32_t* const topic = g.topic;
    const auto padded = static_cast<std::size_t>(g.padded);
    const int last_topic = g.topics - 1;
    const float* const inverse_table = g.inverse_table;
    const __m512 alpha_v = _mm512_set1_ps(g.alpha);
    const __m512 beta_v = _mm512_set1_ps(g.beta);
    const __m512i last = _mm512_set1_epi32(kLanes - 1);
    const __m512i one = _mm512_set1_epi32(1);
    const __m512i zero = _mm512_setzero_si512();
    __m512i d[kBlocks];
    __m512 inv[kBlocks];
    // Topic index of every lane: a topic's one-hot mask is one vector compare per block.
    __m512i lanes[kBlocks];
    for (int j = 0; j < kBlocks; ++j) {
        lanes[j] = _mm512_add_epi32(
            _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
            _mm512_set1_epi32(16 * j));
    }
    for (int j = 0; j < kBlocks; ++j) {
        d[j] = _mm512_loadu_si512(static_cast<const void*>(doc + j * kLanes));
        inv[j] = _mm512_loadu_ps(g.inv + j * kLanes);
    }
    // The pass's uniforms drawn up front, in token order (the same stream as one draw per
    // token): no call inside the loop, which would spill every vector register.
    std::vector<double> uniforms(n);
    for (int pass = 0; pass < passes; ++pass) {
        for (auto& u : uniforms) u = rng.Uniform();
        for (std::size_t t = 0; t < n; ++t) {
            std::int32_t* word = word_topic + static_cast<std::size_t>(words[t]) * padded;
            const int old = topics[t];
            // Loaded before the scalar decrement below is stored: no store-to-load stall.
            __m512i row[kBlocks];
            for (int j = 0; j < kBlocks; ++j) {
                row[j] = _mm512_loadu_si512(static_cast<const void*>(word + j * kLanes));
            }
            if (old >= 0) {
                --word[old];
                --topic[old];
                const __m512 inverse = _mm512_set1_ps(inverse_table[topic[old]]);
                const __m512i old_v = _mm512_set1_epi32(old);
                for (int j = 0; j < kBlocks; ++j) {
                    const __mmask16 mask = _mm512_cmpeq_epi32_mask(lanes[j], old_v);
                    d[j] = _mm512_mask_sub_epi32(d[j], mask, d[j], one);
                    row[j] = _mm512_mask_sub_epi32(row[j], mask, row[j], one);
                    inv[j] = _mm512_mask_mov_ps(inv[j], mask, inverse);
                }
            }
            __m512 c[kBlocks];
            __m512 offset = _mm512_setzero_ps();
            for (int j = 0; j < kBlocks; ++j) {
                const __m512 a = _mm512_add_ps(_mm512_cvtepi32_ps(d[j]), alpha_v);
                const __m512 w = _mm512_add_ps(_mm512_cvtepi32_ps(row[j]), beta_v);
                __m512 x = _mm512_mul_ps(_mm512_mul_ps(a, w), inv[j]);
                x = ScanStep<1>(x, zero);
                x = ScanStep<2>(x, zero);
                x = ScanStep<4>(x, zero);
                x = ScanStep<8>(x, zero);
                c[j] = _mm512_add_ps(offset, x);
                offset = _mm512_add_ps(offset, _mm512_permutexvar_ps(last, x));
            }
            const __m512 target = _mm512_set1_ps(DrawTarget(uniforms[t], _mm512_cvtss_f32(offset)));
            // First k with cumulative > target, over up to 4 blocks per 64-bit word.
            int k = last_topic;
            for (int j0 = 0; j0 < kBlocks; j0 += 4) {
                std::uint64_t above = 0;
                for (int j = j0; j < kBlocks && j < j0 + 4; ++j) {
                    above |=
                        static_cast<std::uint64_t>(_mm512_cmp_ps_mask(c[j], target, _CMP_GT_OQ))
                        << (16 * (j - j0));
                }
                if (above != 0) {
                    k = j0 * kLanes + __builtin_ctzll(above);
                    break;
                }
            }
            if (k > last_topic) k = last_topic;
            topics[t] = k;
            ++word[k];
            ++topic[k];
            const __m512 inverse = _mm512_set1_ps(inverse_table[topic[k]]);
            const __m512i k_v = _mm512_set1_epi32(k);
            for (int j = 0; j < kBlocks; ++j) {
                const __mmask16 mask = _mm512_cmpeq_epi32_mask(lanes[j], k_v);
                d[j] = _mm512_mask_add_epi32(d[j], mask, d[j], one);
                inv[j] = _mm512_mask_mov_ps(inv[j], mask, inverse);
            }
        }
    }
    for (int j = 0; j < kBlocks; ++j) {
        _mm512_storeu_si512(static_cast<void*>(doc + j * kLanes), d[j]);
        _mm512_storeu_ps(g.inv + j * kLanes, inv[j]);
    }
}
#endif

// The sweep the library uses: registers for up to 128 topics with AVX-512, else the reference.
inline void SweepDocument(const GlobalCounts& g, std::int32_t* doc, const std::int32_t* words,
                          std::int32_t* topics, std::size_t n, int passes, Rng& rng,
                          float* scratch) {
#if defined(__AVX512F__)
    switch (g.padded / kLanes) {
        case 1:
            return SweepDocumentAvx512<1>(g, doc, words, topics, n, passes, rng);
        case 2:
            return SweepDocumentAvx512<2>(g, doc, words, topics, n, passes, rng);
        case 3:
            return SweepDocumentAvx512<3>(g, doc, words, topics, n, passes, rng);
        case 4:
            return SweepDocumentAvx512<4>(g, doc, words, topics, n, passes, rng);
        case 5:
            return SweepDocumentAvx512<5>(g, doc, words, topics, n, passes, rng);
        case 6:
            return SweepDocumentAvx512<6>(g, doc, words, topics, n, passes, rng);
        case 7:
            return SweepDocumentAvx512<7>(g, doc, words, topics, n, passes, rng);
        case 8:
            return SweepDocumentAvx512<8>(g, doc, words, topics, n, passes, rng);
        default:
            break;
    }
#endif
    SweepDocumentScalar(g, doc, words, topics, n, passes, rng, scratch);
}

}  // namespace oe3d::topics::internal
