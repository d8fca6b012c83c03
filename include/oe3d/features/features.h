// The feature pipeline of the paper (Kasaei, IROS 2019, section III-A): keypoints on a voxel
// grid, surface normals, and a spin image (Johnson and Hebert, 1999) at each keypoint computed
// over the WHOLE view, with PCL's exact definition of the spin image.
//
// The parts are in keypoints.h (VoxelGrid keypoints), normals.h (NormalEstimation), spin_image.h
// (SpinImageEstimation) and colour.h; ExtractFeatures chains them and, unlike PCL, computes
// normals only where the spin images read them: at the keypoints, plus at their support points
// when support_angle_cos > 0. Normals are flipped toward the cloud's sensor origin (PCL's
// default viewpoint; (0, 0, 0) unless the file's VIEWPOINT says otherwise).
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "oe3d/core/types.h"
#include "oe3d/features/colour.h"
#include "oe3d/features/keypoints.h"
#include "oe3d/io/point_cloud.h"

namespace oe3d::features {

// Every parameter of the pipeline. Defaults are the paper's (Table I, bold) and the reference
// code's where the paper is silent.
struct FeatureParams {
    float voxel_size = 0.02f;  // VS, metres
    KeypointMode keypoint_mode = KeypointMode::kNearestToCentroid;
    float normal_radius = 0.05f;     // metres; PCA over the whole cloud within this radius
    int image_width = 8;             // IW: (IW + 1) x (2 IW + 1) bins
    float support_length = 0.09f;    // SL, metres
    float support_angle_cos = 0.0f;  // 0 = off; else points whose normal makes a larger angle
                                     // with the keypoint's normal are ignored (PCL semantics)
    int min_points = 10;             // fewer finite points than this: InvalidInput
    int threads = 1;                 // 0 = every core
    // ESF (esf.h), a global shape descriptor beside the spin images: computed only when `esf`
    // is on (learning::AgentParams turns it on when its method or channels read it).
    bool esf = false;
    int esf_samples = 20000;     // point triplets
    std::uint64_t esf_seed = 1;  // the triplets' seed: the same view always gets the same bins
    // The colour histogram's space and bins per channel (colour.h); default HSV 8 x 3 x 3.
    ColourParams colour;

    int Bins() const { return (image_width + 1) * (2 * image_width + 1); }
    // Throws InvalidArgument naming the parameter when a value cannot work: voxel_size,
    // normal_radius and support_length must be in (0, 10] metres, image_width in 1..64,
    // support_angle_cos in [0, 1], min_points >= 1, threads in 0..1024, esf_samples in
    // 1..1000000, 1..64 colour bins per channel; NaN never passes.
    void Validate() const;
    // A stable text form of every field that changes the result (all but threads), used as a
    // cache key and recorded in results, e.g.
    // "vs=0.02;kp=centroid;nr=0.05;iw=8;sl=0.09;sac=0;min=10". With esf on it ends in
    // ";esf=<samples>,<seed>", and a colour histogram other than HSV 8x3x3 adds
    // ";colour=<space><bins>" (e.g. ";colour=lab4x4x4"): the key of the defaults is the key
    // every cache written before issue 12 holds.
    std::string Key() const;

    // The text form of every field but threads, one name each, in this order: voxel_size,
    // keypoint_mode (nearest-to-centroid | nearest-to-centre), normal_radius, image_width,
    // support_length, support_angle_cos, min_points, esf (true | false), esf_samples,
    // esf_seed, colour_space (hsv | rgb | lab), colour_bins ("8x3x3"). Numbers print as the
    // shortest text that reads back to the same value (core/text.h).
    std::vector<std::pair<std::string, std::string>> Fields() const;
    // Sets the field `name` from its Fields() text and returns true; returns false (changing
    // nothing) when `name` is not one of Fields()' names, so that a caller can try its own;
    // throws InvalidArgument("feature parameter <name>: ...") for a value that does not parse.
    // It does not Validate().
    bool Set(std::string_view name, std::string_view value);
};

// What the pipeline makes of one object view.
struct ViewFeatures {
    // Dim: (keypoints, 3) keypoint positions.
    FeatureMatrix keypoints;
    // Dim: (keypoints, Bins()); row i is the spin image at keypoint i, each row sums to 1
    // (a row with no neighbour in its support is all zeros).
    FeatureMatrix spin_images;
    // Optional colour channel (issue 7): the colour histogram of the view's points
    // (FeatureParams::colour, default HSV 8 x 3 x 3) summing to 1, empty when the view has no
    // colour.
    Vector colour;
    // Dim: (kEsfBins) summing to 1 (esf.h); empty unless FeatureParams::esf was on.
    Vector esf;
    // The size channel (issue 12; ESF and spin image histograms are blind to it): the largest
    // distance from the centroid of the view's points to one of them, in metres; 0 for features
    // stored before it was measured, which the channel then leaves out.
    float radius = 0.0f;
};

// True for a measured ViewFeatures::radius: a positive finite number. Anything else is "none",
// which the size channel leaves out, the memory stores as no radius and the agent keeps as 0.
inline bool RadiusMeasured(float radius) { return radius > 0.0f && std::isfinite(radius); }
// True for a radius a stored view or agent may hold: measured, or 0 (none).
inline bool RadiusStorable(float radius) { return radius == 0.0f || RadiusMeasured(radius); }

// ViewFeatures::radius of a view's points (the centroid and distances summed in double); 0 for no
// points, or when the radius is not a finite float.
float ViewRadius(std::span<const Eigen::Vector3f> points);

// Runs the whole pipeline on one view, in parallel with params.threads; the result does not
// depend on the thread count. Throws InvalidArgument for invalid params (Validate) and
// InvalidInput for a cloud with fewer than params.min_points points, or, with esf on, a view
// ESF cannot describe (fewer than 3 distinct points, collinear; esf.h).
ViewFeatures ExtractFeatures(const io::PointCloud& cloud, const FeatureParams& params);

}  // namespace oe3d::features
