// A virtual depth camera: partial views of a mesh resting on a table, as a Kinect-class sensor
// would see them, for evaluating open-ended learning at a scale no recorded data set reaches
// (Kasaei 2019 section V-C; ModelNet-style renders).
//
// Frames: the world is z-up with the table top the plane z = 0; a mesh given to RenderView is
// in metres, already resting on the table (PlaceOnTable). The camera's frame is the optical
// one (x right, y down, z forward). A rendered view holds the points of the mesh the camera
// sees, in world coordinates, with sensor_origin the camera's centre and sensor_orientation
// its rotation (camera to world), as PCD's VIEWPOINT says: the same files every other command
// reads, with normals oriented toward the sensor.
//
// Rendering: the mesh's triangles (both sides: no back-face culling, since model files mix
// windings and leave surfaces open) are rasterised into a z-buffer at the intrinsics. A pixel
// (col, row) has its centre at u = col, v = row (OpenCV's and PCL's convention: a point X in
// the camera frame is seen at u = fx X.x / X.z + cx). Coverage is decided at pixel centres in
// exact integer arithmetic: the projected corners are snapped to 1/256 pixel and a centre on an
// edge belongs to exactly one of the triangles sharing it (the top-left rule of Direct3D and
// OpenGL), so that a closed mesh shows no cracks and no pixel twice. A pixel's depth is the
// exact intersection of its ray with the winning triangle's plane (depth is 1/z-affine in the
// image: perspective-correct), its colour TriangleMesh::ColourAt at the barycentric coordinates
// of that intersection. The table is an opaque infinite plane: a hit below z = 0 is occluded by
// it (nothing of a mesh resting on the table), and the table itself is not output.
//
// A view is the segmented object: an unorganized cloud (height 1, width = points), one point
// per pixel with a return, in row-major pixel order, with pixel[i] = row * width + col and
// image_coords[i] = (col, row) in the sensor's image (saved as PCD fields imX imY, as the
// Washington RGB-D views and `oe3d scene segment`'s objects carry them), colours when
// RenderParams::colour, no normals. An object view is a few thousand points of a 640 x 480
// image: unorganized, its PCD file is a tenth of the organized grid's, and every reader of
// object views (the feature pipeline, the datasets) takes unorganized clouds.
//
// Threading: RenderView, PlaceOnTable and SampleViewpoints are pure functions of their
// arguments; a DepthCamera is immutable after construction and Render may be called on one
// object from many threads at once (each thread keeps its own scratch buffers).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <vector>

#include "oe3d/io/mesh.h"
#include "oe3d/io/point_cloud.h"

namespace oe3d::camera {

// Pinhole intrinsics; the defaults are a Kinect's (fx = fy = 570.3, 640 x 480).
struct Intrinsics {
    int width = 640;
    int height = 480;
    double fx = 570.3;
    double fy = 570.3;
    double cx = 320.0;
    double cy = 240.0;

    // InvalidArgument naming the field: width and height in 1..8192, fx and fy finite in
    // (0, 100000], cx and cy finite within 100000 pixels of the image.
    void Validate() const;
};

// A camera placed at `eye`, looking at `target`, world z up in the image. Looking straight
// down or up (the view direction within 1e-9 of vertical), world +y is up in the image.
struct Viewpoint {
    Eigen::Vector3d eye = Eigen::Vector3d(0.0, -1.0, 0.5);
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

// The camera-to-world rotation of `viewpoint`: its columns are the camera's x (right), y
// (down) and z (forward, toward the target) axes in world coordinates. InvalidArgument for a
// non-finite eye or target, or an eye on the target.
Eigen::Matrix3d CameraToWorld(const Viewpoint& viewpoint);

// Viewpoints on the upper hemisphere around the object.
struct ViewpointRange {
    double min_elevation_deg = 15.0;
    double max_elevation_deg = 75.0;
    double min_distance = 0.6;  // metres from the target; a Kinect's working range
    double max_distance = 1.5;

    // InvalidArgument naming the field: 0 < min_elevation_deg <= max_elevation_deg <= 90,
    // 0 < min_distance <= max_distance <= 100; NaN never passes.
    void Validate() const;
};

// Scales a z-up mesh by `scale` (model units -> metres), centres it over the origin in x and y
// (the centre of its bounding box) and sets its lowest point on z = 0. The arithmetic is in
// double, so the lowest vertex lands exactly on 0. InvalidArgument for a scale that is not
// finite and > 0; InvalidInput for a mesh without faces or whose scaled vertices overflow.
io::TriangleMesh PlaceOnTable(io::TriangleMesh mesh, double scale);

// A y-up mesh (the usual convention of OBJ files) turned z-up: (x, y, z) -> (x, -z, y), a
// rotation of +90 degrees about x (faces and their colours unchanged).
io::TriangleMesh YUpToZUp(io::TriangleMesh mesh);

// `count` viewpoints, seeded: azimuth uniform in [0, 360), elevation and distance uniform in
// the range, looking at `target`: eye = target + distance (cos e cos a, cos e sin a, sin e).
// Rng(seed) draws azimuth, elevation, distance, in that order, for each view in turn, so the
// first k viewpoints of a larger count are the same. InvalidArgument for an invalid range, a
// negative count or a non-finite target.
std::vector<Viewpoint> SampleViewpoints(const ViewpointRange& range, const Eigen::Vector3d& target,
                                        int count, std::uint64_t seed);

// The sensor model of a structured-light Kinect (v1). With `enabled` off the camera is ideal:
// every pixel the mesh covers, at its exact depth, with no range limits. With it on, for each
// pixel, in this order:
//
// 1. Lateral noise (Nguyen, Izadi, Lovell, "Modeling Kinect Sensor Noise for Improved 3D
//    Reconstruction and Tracking", 3DIMPVT 2012, eq. 1):
//        sigma_L(theta) = lateral_base + lateral_angle * theta / (pi/2 - theta)   [pixels]
//    theta is the angle between the pixel's ray and the normal of the face it sees (0 for a
//    pixel that sees no mesh). The pixel measures at (col + du, row + dv), du and dv drawn
//    N(0, sigma_L^2) each and clamped to +-max_lateral: the face (the one the z-buffer holds at
//    the nearest pixel centre), depth and colour are those of the ray through that point, and
//    the point is placed on the ray of (col, row), so silhouettes fray outward and inward.
//    From here on theta is the angle between the pixel's ray and the measured face's normal.
// 2. Missing returns at grazing angles: the return is dropped with probability
//        p(theta) = clamp((theta - dropout_start_deg) / (dropout_end_deg - dropout_start_deg))
//    (none below 60 degrees, every one past 85 by default; a rule of ours, not a fit: Nguyen
//    et al. report that the axial noise grows steeply past 60 degrees and the returns thin out
//    toward 90).
// 3. Axial noise (Nguyen et al. eq. 3 for 10-60 degrees, with their angle term past 60):
//        sigma_z(z, theta) = axial_base + axial_quadratic (z - axial_offset)^2
//                            + axial_angle / sqrt(z) * theta^2 / (pi/2 - theta)^2   [metres]
//    Their fit is of measured, hence quantised, depth: the Gaussian drawn has variance
//    sigma_z^2 - q^2 / 12 (Sheppard's correction; 0 if negative), q the local depth step of
//    4., so that the measured depth spreads by sigma_z.
// 4. Disparity quantisation (Khoshelham and Elberink, "Accuracy and Resolution of Kinect Depth
//    Data for Indoor Mapping Applications", Sensors 12(2), 2012): depth comes from a disparity
//    d = fx * baseline / z in steps of disparity_step pixels (the Kinect's 1/8 pixel), so the
//    depth resolution is q(z) = z^2 * disparity_step / (fx * baseline), growing as z^2:
//    2.9 mm at 1 m and 7.3 cm at 5 m with the defaults (their figure: about 7 cm at 5 m).
//    disparity_step = 0 turns it off.
// 5. Range: no return nearer than min_depth or farther than max_depth (of the measured depth;
//    Khoshelham and Elberink give the Kinect's range as 0.5-5 m, Nguyen et al. measure from
//    0.4 m).
//
// Every draw comes from Rng(seed), pixel by pixel in row-major order over the pixels within
// max_lateral of one the mesh covers: the same seed gives the same cloud bit for bit.
struct NoiseParams {
    bool enabled = true;
    double axial_base = 0.0012;       // metres
    double axial_quadratic = 0.0019;  // metres per square metre
    double axial_offset = 0.4;        // metres
    double axial_angle = 0.0001;      // metres * sqrt(metre)
    double lateral_base = 0.8;        // pixels
    double lateral_angle = 0.035;     // pixels
    double max_lateral = 3.0;         // pixels: the largest lateral offset
    double baseline = 0.075;          // metres between the projector and the IR camera
    double disparity_step = 0.125;    // pixels; 0 = no quantisation
    double dropout_start_deg = 60.0;
    double dropout_end_deg = 85.0;
    double min_depth = 0.4;  // metres
    double max_depth = 5.0;  // metres

    // InvalidArgument naming the field: every value finite; the coefficients, baseline and
    // disparity_step >= 0 (baseline > 0); max_lateral in [0, 16]; 0 <= dropout_start_deg <=
    // dropout_end_deg <= 90; 0 <= min_depth < max_depth <= 100.
    void Validate() const;

    // sigma_z(z, theta) in metres, theta in radians (3. above, before Sheppard's correction).
    double AxialSigma(double z, double theta) const;
    // sigma_L(theta) in pixels, theta in radians, not clamped.
    double LateralSigma(double theta) const;
    // The depth step q(z) in metres at focal length fx (4. above); 0 without quantisation.
    double DepthStep(double z, double fx) const;
    // The probability that a return at angle theta (radians) is dropped (2. above).
    double DropoutProbability(double theta) const;
};

struct RenderParams {
    Intrinsics intrinsics;
    NoiseParams noise;
    bool colour = true;  // colours from TriangleMesh::ColourAt (grey for a mesh without)

    void Validate() const;  // the intrinsics' and the noise's
};

// A renderer that holds the mesh's per-face data (world-space corners, planes, normals) so that
// many views are cheap: a view costs one pass over the vertices, the triangles in front of the
// camera, and the pixels the mesh covers.
class DepthCamera {
  public:
    // Copies what it needs of `mesh` (its colours and textures too, when params.colour).
    // InvalidArgument for invalid params; InvalidInput for a mesh without faces, with a
    // non-finite vertex, a face index out of range or colour arrays of the wrong length.
    DepthCamera(const io::TriangleMesh& mesh, RenderParams params);

    // The view from `viewpoint`, noise drawn from Rng(seed) (see NoiseParams). InvalidArgument
    // for an invalid viewpoint (CameraToWorld) or an eye not above the table (z <= 0). A view
    // in which the mesh is not seen is an empty cloud (with its sensor pose).
    io::PointCloud Render(const Viewpoint& viewpoint, std::uint64_t seed) const;

    const RenderParams& params() const { return params_; }
    // The triangles kept (those of non-zero area).
    std::size_t triangles() const { return faces_.size(); }

  private:
    struct Face {
        std::array<std::uint32_t, 3> corners;
        std::uint32_t mesh_face;  // index into the mesh's faces, for ColourAt
        Eigen::Vector3d normal;   // unit, world frame
    };

    RenderParams params_;
    std::vector<Eigen::Vector3d> vertices_;  // world frame, metres
    std::vector<Face> faces_;
    io::TriangleMesh colour_source_;  // the mesh's faces and colours, when params_.colour
};

// One view: DepthCamera(mesh, params).Render(viewpoint, seed).
io::PointCloud RenderView(const io::TriangleMesh& mesh, const Viewpoint& viewpoint,
                          const RenderParams& params, std::uint64_t seed);

}  // namespace oe3d::camera
