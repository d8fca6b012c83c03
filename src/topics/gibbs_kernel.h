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

#include <cstdint>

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

}  // namespace oe3d::topics::internal
