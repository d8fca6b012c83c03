#include "oe3d/representation/distance.h"

#include <cassert>
#include <cmath>
#include <string>

#include "oe3d/core/error.h"

namespace oe3d::representation {

bool BinsInUnitRange(std::span<const float> bins) {
    for (const float bin : bins) {
        if (!(bin >= 0.0f && bin <= 1.0f + 1e-4f)) return false;
    }
    return true;
}

double ChiSquared(std::span<const float> p, std::span<const float> q) {
    assert(p.size() == q.size());
    double sum = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const float s = p[i] + q[i];
        if (s != 0.0f) {
            const float d = p[i] - q[i];
            sum += static_cast<double>(d * d / s);
        }
    }
    return 0.5 * sum;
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

const char* DistanceKindName(DistanceKind kind) {
    switch (kind) {
        case DistanceKind::kChiSquared:
            return "chi-squared";
        case DistanceKind::kJensenShannon:
            return "jensen-shannon";
        case DistanceKind::kEuclidean:
            return "euclidean";
        case DistanceKind::kManhattan:
            return "manhattan";
    }
    return "chi-squared";
}

DistanceKind ParseDistanceKind(std::string_view name) {
    for (DistanceKind kind : {DistanceKind::kChiSquared, DistanceKind::kJensenShannon,
                              DistanceKind::kEuclidean, DistanceKind::kManhattan}) {
        if (name == DistanceKindName(kind)) return kind;
    }
    throw InvalidArgument("distance: unknown distance '" + std::string(name) +
                          "' (chi-squared, jensen-shannon, euclidean, manhattan)");
}

}  // namespace oe3d::representation
