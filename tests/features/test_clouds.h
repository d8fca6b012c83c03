// Synthetic clouds with known geometry, shared by the features tests.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <vector>

#include "oe3d/core/random.h"

namespace oe3d::features::testing {

// Squared distance in nanoflann's and FLANN's order of operations (the tests are built with
// -ffp-contract=off, like the library, so this rounds exactly as the kd-tree does).
inline float SquaredDistance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    float sum = 0.0f;
    for (int d = 0; d < 3; ++d) {
        const float diff = a[d] - b[d];
        sum += diff * diff;
    }
    return sum;
}

// Uniform in [-0.5, 0.5)^3 * size, seeded.
inline std::vector<Eigen::Vector3f> RandomBox(std::size_t n, float size, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<Eigen::Vector3f> points(n);
    for (auto& p : points) {
        for (int d = 0; d < 3; ++d) {
            p[d] = static_cast<float>((rng.Uniform() - 0.5) * size);
        }
    }
    return points;
}

// A noisy sample of the sphere of `radius` around `centre`.
inline std::vector<Eigen::Vector3f> RandomSphere(std::size_t n, float radius,
                                                 const Eigen::Vector3f& centre,
                                                 std::uint64_t seed) {
    Rng rng(seed);
    std::vector<Eigen::Vector3f> points;
    while (points.size() < n) {
        Eigen::Vector3d d(rng.Uniform() * 2 - 1, rng.Uniform() * 2 - 1, rng.Uniform() * 2 - 1);
        const double norm = d.norm();
        if (norm < 0.1 || norm > 1.0) continue;
        points.push_back(centre + (d / norm * radius).cast<float>());
    }
    return points;
}

// A regular grid on the plane z = z0 (spacing `step`, `side` x `side` points) centred on (0,0).
inline std::vector<Eigen::Vector3f> PlaneGrid(int side, float step, float z0) {
    std::vector<Eigen::Vector3f> points;
    for (int i = 0; i < side; ++i) {
        for (int j = 0; j < side; ++j) {
            points.emplace_back((static_cast<float>(i) - static_cast<float>(side - 1) / 2) * step,
                                (static_cast<float>(j) - static_cast<float>(side - 1) / 2) * step,
                                z0);
        }
    }
    return points;
}

}  // namespace oe3d::features::testing
