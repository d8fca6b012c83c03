// What the agent fuzz targets ask of an agent a decoder accepted: it must recognize a view of
// its params' width, ranking every category once with no NaN distance, or refuse it with
// InvalidInput (a one-line error: the state's feature params and its method's width are not
// checked against each other when a state is loaded); any other exception, a crash or garbage later
// means a corrupted blob was not refused when it was read.
#pragma once

#include <cmath>

#include "oe3d/core/error.h"
#include "oe3d/features/colour.h"
#include "oe3d/learning/agent.h"

namespace oe3d::fuzz {

inline void Probe(const learning::Agent& agent) {
    const int bins = agent.params().features.Bins();
    features::ViewFeatures view;
    view.spin_images = FeatureMatrix::Zero(4, bins);
    for (Eigen::Index r = 0; r < view.spin_images.rows(); ++r) {
        view.spin_images(r, (r * 7) % bins) = 1.0f;
    }
    view.colour = Vector::Constant(features::kColourBins, 1.0f / features::kColourBins);
    learning::Recognition answer;
    try {
        answer = agent.Recognize(view);
    } catch (const InvalidInput&) {
        return;
    }
    if (answer.ranking.size() != agent.Categories().size()) __builtin_trap();
    for (const auto& score : answer.ranking) {
        if (std::isnan(score.distance)) __builtin_trap();
    }
}

}  // namespace oe3d::fuzz
