// Small synthetic object views for the memory tests: spin images of a category are noisy
// copies of that category's random prototype rows, so recognition has a right answer.
#pragma once

#include <cstdint>
#include <vector>

#include "../representation/synthetic_data.h"
#include "oe3d/core/random.h"
#include "oe3d/features/features.h"
#include "oe3d/learning/agent.h"

namespace oe3d::memory::testing {

// Parameters small enough for fast tests: few words and topics, short Gibbs runs.
inline learning::AgentParams SmallParams(const std::string& method) {
    learning::AgentParams params;
    params.method.method = method;
    params.method.shared_words = 12;
    params.method.topics = 6;
    params.method.specific_words = 5;
    params.method.gibbs_iterations = 5;
    params.method.rejuvenation_tokens = 50;
    params.method.kmeans_iterations = 10;
    params.method.seed = 7;
    return params;
}

// One view of category `category` (any integer), deterministic in (category, view, seed).
inline features::ViewFeatures SyntheticView(int category, int view, int keypoints = 24,
                                            int bins = 153, std::uint64_t seed = 1) {
    Rng prototype_rng(seed * 1000003u + static_cast<std::uint64_t>(category));
    Rng rng = Rng(seed).Fork(static_cast<std::uint64_t>(category) * 100003u +
                             static_cast<std::uint64_t>(view));
    constexpr int kPrototypes = 4;
    FeatureMatrix prototypes(kPrototypes, bins);
    for (int p = 0; p < kPrototypes; ++p) {
        for (int b = 0; b < bins; ++b) {
            prototypes(p, b) = static_cast<float>(prototype_rng.Uniform() < 0.2 ? 1.0 : 0.0);
        }
    }
    features::ViewFeatures result;
    result.keypoints.resize(keypoints, 3);
    result.spin_images.resize(keypoints, bins);
    for (int k = 0; k < keypoints; ++k) {
        const auto p = static_cast<int>(rng.Below(kPrototypes));
        double sum = 0.0;
        for (int b = 0; b < bins; ++b) {
            const double value = prototypes(p, b) + 0.3 * rng.Uniform();
            result.spin_images(k, b) = static_cast<float>(value);
            sum += value;
        }
        result.spin_images.row(k) /= static_cast<float>(sum);
        for (int d = 0; d < 3; ++d) result.keypoints(k, d) = static_cast<float>(rng.Uniform());
    }
    result.esf = oe3d::testing::SyntheticEsf(result.spin_images);  // for the esf method
    return result;
}

// A pool of `views` views over `categories` categories, stacked into one matrix.
inline FeatureMatrix SyntheticPool(int categories, int views, std::uint64_t seed = 99) {
    std::vector<features::ViewFeatures> parts;
    Eigen::Index rows = 0;
    for (int c = 0; c < categories; ++c) {
        for (int v = 0; v < views; ++v) {
            parts.push_back(SyntheticView(c, 1000 + v, 24, 153, seed));
            rows += parts.back().spin_images.rows();
        }
    }
    FeatureMatrix pool(rows, 153);
    Eigen::Index at = 0;
    for (const auto& part : parts) {
        pool.middleRows(at, part.spin_images.rows()) = part.spin_images;
        at += part.spin_images.rows();
    }
    return pool;
}

}  // namespace oe3d::memory::testing
