// Pictures of a segmented scene with each object outlined and labelled, as PNG (cairo).
//
// An organized scene is drawn as the camera saw it: each point's colour at its pixel (its
// depth in grey when the cloud has no colour), each object's outline traced on its pixel
// mask and its image box drawn around it. An unorganized scene is drawn from above: every
// point projected onto the table plane, objects outlined by their projected bounding box.
// Labels are placed so that they do not overlap each other and stay inside the picture
// (PlaceLabels) as long as there is room.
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

// A rectangle in picture coordinates (pixels, y down).
struct Rect {
    double x = 0.0;
    double y = 0.0;
    double w = 0.0;
    double h = 0.0;

    bool Overlaps(const Rect& o) const {
        return x < o.x + o.w && o.x < x + w && y < o.y + o.h && o.y < y + h;
    }
};

// Where to draw the labels of objects whose outlines are `boxes`, labels[i] of size
// sizes[i] (w, h; x, y ignored) beside boxes[i], in a width x height picture: each label
// takes the first free place (overlapping no label placed before it, inside the picture) of
// the two rows above the box and the two below it (at its left, then its right corner), the
// columns beside it, then a grid over the picture nearest first; when every place is taken,
// the one overlapping the least. Labels larger than the picture are put at its top-left.
std::vector<Rect> PlaceLabels(const std::vector<Rect>& boxes, const std::vector<Rect>& sizes,
                              int width, int height);

// Draws `scene` with the objects of `segmentation`; labels[i] names objects[i] (empty
// labels: the object's index). Throws InvalidArgument when labels has another size than the
// objects, IoError when the PNG cannot be written.
void RenderScene(const io::PointCloud& scene, const Segmentation& segmentation,
                 const std::vector<ObjectLabel>& labels, const std::filesystem::path& path);

}  // namespace oe3d::scene
