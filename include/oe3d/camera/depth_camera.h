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
// Threading: RenderView is a pure function of its arguments (thread-safe).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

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

    void Validate() const;  // InvalidArgument naming the field
};

// A camera placed at `eye`, looking at `target`, world z up in the image.
struct Viewpoint {
    Eigen::Vector3d eye = Eigen::Vector3d(0.0, -1.0, 0.5);
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

// Viewpoints on the upper hemisphere around the object.
struct ViewpointRange {
    double min_elevation_deg = 15.0;
    double max_elevation_deg = 75.0;
    double min_distance = 0.6;  // metres from the target; a Kinect's working range
    double max_distance = 1.5;

    void Validate() const;
};

}  // namespace oe3d::camera
