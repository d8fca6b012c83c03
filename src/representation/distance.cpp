#include "oe3d/representation/distance.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "enum_names.h"
#include "oe3d/core/error.h"

namespace oe3d::representation {

bool BinsInUnitRange(std::span<const float> bins) {
    // Blocks without an early exit inside, so that the compiler vectorises the test (a memory
    // open checks every stored histogram: 900,000 bins at 10,000 bow instances).
    constexpr std::size_t kBlock = 256;
    for (std::size_t i = 0; i < bins.size(); i += kBlock) {
        const std::size_t end = std::min(bins.size(), i + kBlock);
        int bad = 0;
        for (std::size_t j = i; j < end; ++j) {
            // `&`, not `&&`: both comparisons without a branch (NaN fails both).
            bad |= static_cast<int>(!((bins[j] >= 0.0f) & (bins[j] <= 1.0f + 1e-4f)));
        }
        if (bad != 0) return false;
    }
    return true;
}

namespace {

// Chi-squared's float terms of one block of bins, vectorised (the same IEEE operations as one
// at a time): terms[j] = (p - q)^2 / (p + q) of bin j, 0 where p + q = 0.
constexpr std::size_t kChiBlock = 64;
inline void ChiSquaredTerms(const float* p, const float* q, std::size_t m, float* terms) {
    for (std::size_t j = 0; j < m; ++j) {
        const float s = p[j] + q[j];
        const float d = p[j] - q[j];
        terms[j] = s != 0.0f ? d * d / s : 0.0f;
    }
}

}  // namespace

double ChiSquared(std::span<const float> p, std::span<const float> q) {
    assert(p.size() == q.size());
    // The float terms of a block are computed vectorised (the same IEEE operations as one at a
    // time), then added in double in their order: bit for bit the sequential sum. A bin with
    // p + q = 0 adds +0, which leaves the (never -0) sum as it is.
    float terms[kChiBlock];
    double sum = 0.0;
    for (std::size_t i = 0; i < p.size(); i += kChiBlock) {
        const std::size_t m = std::min(kChiBlock, p.size() - i);
        ChiSquaredTerms(p.data() + i, q.data() + i, m, terms);
        for (std::size_t j = 0; j < m; ++j) sum += static_cast<double>(terms[j]);
    }
    return 0.5 * sum;
}

void ChiSquaredToRows(std::span<const float> p, std::span<const std::span<const float>> rows,
                      std::span<double> out) {
    assert(rows.size() == out.size());
    // Four rows at a time: each row's terms as ChiSquared computes them, and its sum in the same
    // order, but four independent sums interleaved, so that the additions (each waits for the
    // one before it in a single sum) overlap.
    constexpr std::size_t kRows = 4;
    float terms[kRows][kChiBlock];
    std::size_t r = 0;
    for (; r + kRows <= rows.size(); r += kRows) {
        double sum[kRows] = {0.0, 0.0, 0.0, 0.0};
        for (std::size_t k = 0; k < kRows; ++k) assert(rows[r + k].size() == p.size());
        for (std::size_t i = 0; i < p.size(); i += kChiBlock) {
            const std::size_t m = std::min(kChiBlock, p.size() - i);
            for (std::size_t k = 0; k < kRows; ++k) {
                ChiSquaredTerms(p.data() + i, rows[r + k].data() + i, m, terms[k]);
            }
            for (std::size_t j = 0; j < m; ++j) {
                for (std::size_t k = 0; k < kRows; ++k) sum[k] += static_cast<double>(terms[k][j]);
            }
        }
        for (std::size_t k = 0; k < kRows; ++k) out[r + k] = 0.5 * sum[k];
    }
    for (; r < rows.size(); ++r) out[r] = ChiSquared(p, rows[r]);
}

double JensenShannon(std::span<const float> p, std::span<const float> q) {
    assert(p.size() == q.size());
    double sum = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double a = p[i];
        const double b = q[i];
        const double m = 0.5 * (a + b);
        if (a > 0.0) sum += a * std::log(a / m);
        if (b > 0.0) sum += b * std::log(b / m);
    }
    return 0.5 * sum;
}

double SquaredEuclidean(std::span<const float> p, std::span<const float> q) {
    assert(p.size() == q.size());
    // Float lanes (vectorisable), folded into double every block so that long vectors keep
    // their precision.
    double sum = 0.0;
    std::size_t i = 0;
    constexpr std::size_t kBlock = 256;
    while (i < p.size()) {
        const std::size_t end = std::min(p.size(), i + kBlock);
        float block = 0.0f;
        for (; i < end; ++i) {
            const float d = p[i] - q[i];
            block += d * d;
        }
        sum += block;
    }
    return sum;
}

double Euclidean(std::span<const float> p, std::span<const float> q) {
    return std::sqrt(SquaredEuclidean(p, q));
}

double Manhattan(std::span<const float> p, std::span<const float> q) {
    assert(p.size() == q.size());
    double sum = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) sum += std::fabs(p[i] - q[i]);
    return sum;
}

double HistogramDistance(DistanceKind kind, std::span<const float> p, std::span<const float> q) {
    switch (kind) {
        case DistanceKind::kChiSquared:
            return ChiSquared(p, q);
        case DistanceKind::kJensenShannon:
            return JensenShannon(p, q);
        case DistanceKind::kEuclidean:
            return Euclidean(p, q);
        case DistanceKind::kManhattan:
            return Manhattan(p, q);
    }
    return ChiSquared(p, q);
}

void HistogramDistances(DistanceKind kind, std::span<const float> p,
                        std::span<const std::span<const float>> rows, std::span<double> out) {
    assert(rows.size() == out.size());
    if (kind == DistanceKind::kChiSquared) {
        ChiSquaredToRows(p, rows, out);
        return;
    }
    for (std::size_t r = 0; r < rows.size(); ++r) out[r] = HistogramDistance(kind, p, rows[r]);
}

const char* DistanceKindName(DistanceKind kind) {
    return oe3d::detail::NameOf(detail::kDistanceNames, kind);
}

DistanceKind ParseDistanceKind(std::string_view name) {
    return oe3d::detail::ParseName(detail::kDistanceNames, "distance", name);
}

}  // namespace oe3d::representation
