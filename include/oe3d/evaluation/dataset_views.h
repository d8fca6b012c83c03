// From io's dataset listing to what the evaluation uses: the labelled set and the features of
// every view (through the feature cache).
#pragma once

#include <filesystem>
#include <vector>

#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/evaluation/labelled_set.h"
#include "oe3d/io/dataset.h"

namespace oe3d::evaluation {

// Categories keep the dataset's order; instances are numbered in order of first appearance.
// A dataset without instances (io::Dataset::has_instances false) gives kNoInstance for all.
LabelledSet FromDataset(const io::Dataset& dataset);

// io::LoadCloud + features::ExtractFeatures with `params` (run on one thread per view: the
// cache parallelises over views).
ComputeFeatures PipelineFeatures(const features::FeatureParams& params);

}  // namespace oe3d::evaluation
