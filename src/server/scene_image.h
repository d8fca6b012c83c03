// The pictures the teaching page shows of a segmented scene (private to the server module): the
// camera image of an organized cloud (each point's colour at its pixel), or a view from above
// the table of an unorganized one; which object each pixel shows (for outlines and clicks); the
// image as PNG; and the points for the 3D view.
//
// Threading: pure functions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "oe3d/io/point_cloud.h"
#include "oe3d/scene/segmentation.h"

namespace oe3d::server {

struct SceneImage {
    int width = 0;
    int height = 0;
    bool camera = true;               // the camera's image; else a view from above the table
    std::vector<std::uint8_t> rgb;    // Dim: (height * width * 3), row-major
    std::vector<std::int16_t> owner;  // Dim: (height * width): object index, -1 none
};

// One row's run of an object's pixels: columns col_min..col_max inclusive of image row `row`.
struct PixelRun {
    int row = 0;
    int col_min = 0;
    int col_max = 0;
};

// The picture of `scene`: the camera image when it is organized (its depth in grey where it
// has no colour), else the points seen from above the table (plane of `segmentation`), at most
// max_side pixels wide or high.
SceneImage MakeSceneImage(const io::PointCloud& scene, const scene::Segmentation& segmentation,
                          int max_side = 640);

// runs[o]: the pixels of object o, row by row (rows ascending, runs left to right).
std::vector<std::vector<PixelRun>> ObjectRuns(const SceneImage& image, std::size_t objects);

// The image as a PNG file's bytes (cairo). IoError if cairo fails.
std::string EncodePng(const SceneImage& image);

// The 3D view's points, little-endian: uint32 n; n x 3 float32 positions (the cloud's frame,
// metres); n x 3 uint8 colours; a zero byte when n is odd; n int16 owners (object index, -1 none,
// -2 table). Every k-th point of the scene, k = ceil(size / max_points).
std::string EncodePoints(const io::PointCloud& scene, const scene::Segmentation& segmentation,
                         std::size_t max_points);

}  // namespace oe3d::server
