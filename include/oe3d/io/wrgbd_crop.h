// Cropped views of the Washington RGB-D Object Dataset (K. Lai, L. Bo, X. Ren, D. Fox, "A
// Large-Scale Hierarchical Multi-View RGB-D Object Dataset", ICRA 2011), the distribution most
// copies of that dataset are: for each view <cat>_<inst>_<video>_<frame>,
//   _depthcrop.png  16-bit grey PNG, depth in millimetres, 0 = no measurement;
//   _crop.png       the RGB crop, same size (any PNG colour type; alpha is dropped);
//   _maskcrop.png   optional, same size: the object's pixels are non-zero;
//   _loc.txt        "x,y": the crop's top-left corner (column, row) in the 640 x 480 frame.
// A view is named by its _depthcrop.png; the other files are found beside it.
//
// The crop's rule: colour crop and mask of the depth crop's size, its corner inside the frame
// (0 <= x < frame_width, 0 <= y < frame_height), and no larger than the frame. It may run past
// the frame's right or bottom edge: some of the distribution's views do (lint_roller_1_1_40
// puts a 53 x 185 crop at (153, 303) in the 480-row frame), and such a view reads as any other,
// its pixels past the edge back-projected with frame coordinates past the edge, without warning.
//
// Back-projection (pinhole, the dataset's Kinect depth intrinsics of the full frame, as its
// depthToCloud.m): a crop pixel (u, v) with depth d > 0 is the frame pixel (U, V) = (x + u,
// y + v) and the point, in metres,
//     X = (U - cx) * Z / fx,   Y = (V - cy) * Z / fy,   Z = d / depth_units_per_metre
// in the camera frame: origin at the depth camera, X right, Y down, Z forward along the optical
// axis (the frame of organized Kinect clouds from PCL/OpenNI, and of fixtures/scenes). The
// dataset's own PCD files (fixtures/objects/wrgbd_*.pcd) use (X, Z, -Y) instead (y is the depth
// axis, z up) and OpenNI's fx = fy = 570.3422; CropFrame::kWrgbdPcd and those intrinsics
// reproduce them. Spin images do not depend on the frame, but the voxel grid that picks
// keypoints is axis-aligned, so one frame per dataset keeps keypoints comparable.
//
// Points: one per crop pixel with d > 0 and, when a mask is read, a non-zero mask; with
// depth_band > 0 also |Z - Zc| <= depth_band, Zc the crop's central depth (the median depth of
// the kept pixels in the middle half of the crop's width and height, else of all kept pixels).
// Row-major crop order. The cloud is organized as the crop (width x height, pixel[i] = v * width
// + u), image_coords are (U, V) as the dataset's PCD imX imY, colours come from _crop.png,
// sensor_origin is the origin.
//
// Errors (one line, naming the file at fault): a missing file is IoError; a depth PNG that is
// not 16-bit grey, a _crop.png or _maskcrop.png of another size than the depth crop, a
// _loc.txt that is not two non-negative integers "x,y", a corner outside the frame
// (frame_width x frame_height) or a crop larger than it, a file that is not a PNG or is corrupt,
// and a crop without a single valid depth pixel (all zero, or none inside the mask or the band)
// are FormatError; invalid params are InvalidArgument.
//
// Threading: free functions without shared state; call them from any thread.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "oe3d/io/point_cloud.h"

namespace oe3d::io {

enum class CropFrame {
    kCamera,    // X right, Y down, Z forward (default)
    kWrgbdPcd,  // the dataset's PCD files: (X, Z, -Y), y forward, z up
};

// How a crop becomes points. Defaults: the Washington RGB-D Kinect, every valid depth pixel.
struct WrgbdCropParams {
    float fx = 570.3f;  // focal lengths, pixels
    float fy = 570.3f;
    float cx = 320.0f;  // principal point in the full frame, pixels
    float cy = 240.0f;
    int frame_width = 640;  // the full frame the crop was cut from, pixels
    int frame_height = 480;
    float depth_units_per_metre = 1000.0f;  // depth PNG units per metre (millimetres)
    bool use_mask = true;                   // read _maskcrop.png when it exists; false ignores it
    // 0 = off. Else, metres: keep only points within this of the crop's central depth (drops
    // the background and table a crop without a mask shows; 0.15 suits the dataset's objects).
    float depth_band = 0.0f;
    CropFrame frame = CropFrame::kCamera;
    // 1: every PNG decoded on the calling thread. 2: the colour crop (and the mask) decoded on
    // a second thread while the depth crop decodes on this one (for reading one view at a
    // time; a loader that reads many views in parallel keeps 1). The result is the same.
    int decode_threads = 1;

    // InvalidArgument naming the field: fx, fy, depth_units_per_metre finite and > 0; cx, cy
    // finite; frame sizes in 1..65535; depth_band finite and >= 0; decode_threads 1 or 2.
    void Validate() const;
};

// The files of one view.
struct WrgbdCropFiles {
    std::filesystem::path depth;   // <stem>_depthcrop.png
    std::filesystem::path colour;  // <stem>_crop.png
    std::filesystem::path mask;    // <stem>_maskcrop.png (may not exist)
    std::filesystem::path loc;     // <stem>_loc.txt
};

// True when the file name ends in "_depthcrop.png" (case-insensitive).
bool IsWrgbdDepthCrop(const std::filesystem::path& path);

// The files beside a _depthcrop.png; InvalidInput when `depth` is not named so.
WrgbdCropFiles WrgbdCropFilesOf(const std::filesystem::path& depth);

// The files a view reads, in a fixed order: the depth crop, colour crop and loc file, plus the
// mask when params.use_mask and it exists.
std::vector<std::filesystem::path> WrgbdCropInputs(const std::filesystem::path& depth,
                                                   const WrgbdCropParams& params = {});

// Reads a view given by its _depthcrop.png.
PointCloud LoadWrgbdCrop(const std::filesystem::path& depth, const WrgbdCropParams& params = {});

// One view's file contents in memory (used by the fuzzers); `names` name them in messages.
struct WrgbdCropBytes {
    std::span<const std::uint8_t> depth;
    std::span<const std::uint8_t> colour;
    std::span<const std::uint8_t> loc;
    std::optional<std::span<const std::uint8_t>> mask;  // nullopt: no mask
    WrgbdCropFiles names;
};

PointCloud ParseWrgbdCrop(const WrgbdCropBytes& bytes, const WrgbdCropParams& params = {});

}  // namespace oe3d::io
