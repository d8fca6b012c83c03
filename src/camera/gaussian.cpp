#include "gaussian.h"

#include <array>
#include <cmath>
#include <cstddef>

namespace oe3d::camera::detail {
namespace {

constexpr std::size_t kLayers = 128;
// The start of the tail and the area of each layer, for 128 layers (Marsaglia and Tsang).
constexpr double kTailStart = 3.442619855899;
constexpr double kLayerArea = 9.91256303526217e-3;

struct Ziggurat {
    // x[i]: the right edge of layer i (x[0] = area / f(r), the base layer's width as a
    // rectangle; x[1] = r; x[128] = 0); ratio[i] = x[i + 1] / x[i], the share of layer i that
    // lies wholly under the density.
    std::array<double, kLayers + 1> x{};
    std::array<double, kLayers> ratio{};

    Ziggurat() {
        double f = std::exp(-0.5 * kTailStart * kTailStart);
        x[0] = kLayerArea / f;
        x[1] = kTailStart;
        x[kLayers] = 0.0;
        for (std::size_t i = 2; i < kLayers; ++i) {
            x[i] = std::sqrt(-2.0 * std::log(kLayerArea / x[i - 1] + f));
            f = std::exp(-0.5 * x[i] * x[i]);
        }
        for (std::size_t i = 0; i < kLayers; ++i) ratio[i] = x[i + 1] / x[i];
    }
};

const Ziggurat& Tables() {
    static const Ziggurat tables;
    return tables;
}

}  // namespace

double Gaussian::Next() {
    const Ziggurat& z = Tables();
    for (;;) {
        const std::uint64_t bits = rng_.Next();
        const auto layer = static_cast<std::size_t>(bits & (kLayers - 1));
        const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;  // [-1, 1)
        if (std::abs(u) < z.ratio[layer]) return u * z.x[layer];
        if (layer == 0) return Tail(u < 0.0);
        // The wedge of layer i, between the density at x[i] and at x[i + 1].
        const double x = u * z.x[layer];
        const double f0 = std::exp(-0.5 * (z.x[layer] * z.x[layer] - x * x));
        const double f1 = std::exp(-0.5 * (z.x[layer + 1] * z.x[layer + 1] - x * x));
        if (f1 + rng_.Uniform() * (f0 - f1) < 1.0) return x;
    }
}

double Gaussian::Tail(bool negative) {
    // Marsaglia's tail method beyond r: x = -log(u1) / r, accepted when -2 log(u2) > x^2.
    double x = 0.0;
    double y = 0.0;
    do {
        x = std::log(1.0 - rng_.Uniform()) / kTailStart;  // 1 - U is in (0, 1]
        y = std::log(1.0 - rng_.Uniform());
    } while (-2.0 * y < x * x);
    return negative ? x - kTailStart : kTailStart - x;
}

}  // namespace oe3d::camera::detail
