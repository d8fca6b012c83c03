// Pictures of a segmented scene with each object outlined and labelled, as PNG (cairo).
//
// An organized scene is drawn as the camera saw it: each point's colour at its pixel (its
// depth in grey when the cloud has no colour), each object's outline traced on its pixel
// mask and its image box drawn around it. An unorganized scene is drawn from above: every
// point projected onto the table plane, objects outlined by their projected convex hull.
//
// Threading: a pure function of its arguments, writing only `path`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "oe3d/io/point_cloud.h"
#include "oe3d/scene/segmentation.h"

namespace oe3d::scene {

struct ObjectLabel {
    std::string text;      // e.g. "0 mug 0.123" (drawn beside the object)
    bool unknown = false;  // drawn in grey instead of a colour of its own
};

// Draws `scene` with the objects of `segmentation`; labels[i] names objects[i] (empty
// labels: the object's index). Throws InvalidArgument when labels has another size than the
// objects, IoError when the PNG cannot be written.
void RenderScene(const io::PointCloud& scene, const Segmentation& segmentation,
                 const std::vector<ObjectLabel>& labels, const std::filesystem::path& path);

}  // namespace oe3d::scene
