// The table-top segmentation options of `oe3d scene ...`, for the commands that segment scenes
// the same way (serve): the same names, defaults and meanings (scene::SegmentationParams).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "oe3d/scene/segmentation.h"

namespace oe3d::cli {

struct SegmentationOptions {
    scene::SegmentationParams params;
    std::string up;
    std::string segmenter = scene::SegmenterName(scene::SegmentationParams{}.segmenter);

    // params with --up and --segmenter applied, validated (InvalidArgument).
    scene::SegmentationParams Resolve() const;
};

// Adds --up, --max-plane-angle, ..., --min-cluster-size, --max-cluster-size and --seed (the
// seed of every random choice: RANSAC's, and the new memory's method's where one is created).
void AddSegmentationOptions(CLI::App& app, SegmentationOptions& options);

}  // namespace oe3d::cli
