// The segmentation parameters a Settings names (C++20: for the node's library side only).
#pragma once

#include "oe3d/scene/segmentation.h"
#include "settings.h"

namespace oe3d::ros_node {

// scene::SegmentationParams from the settings, validated (InvalidArgument naming the parameter).
scene::SegmentationParams SegmentationOf(const Settings& settings);

}  // namespace oe3d::ros_node
