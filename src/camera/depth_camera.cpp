#include "oe3d/camera/depth_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>

#include "gaussian.h"
#include "oe3d/core/error.h"
#include "oe3d/core/random.h"
#include "oe3d/core/text.h"
#include "zbuffer.h"

namespace oe3d::camera {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
// A hit this far below the table top (metres) is still on it: the underside of a mesh resting
// on the table has z = 0 up to rounding.
constexpr double kTableTolerance = 1e-6;

std::string Text(double value) { return NumberText(value); }

void RequireFinite(double value, const char* name) {
    if (!std::isfinite(value)) throw InvalidArgument(std::string(name) + " must be finite");
}

// theta / (pi/2 - theta), the angle factor of Nguyen et al.'s fits (infinite at 90 degrees).
double GrazingRatio(double theta) {
    const double rest = std::numbers::pi / 2.0 - theta;
    return rest > 0.0 ? theta / rest : std::numeric_limits<double>::infinity();
}

// What one Render call needs per view, kept per thread so that views allocate nothing once the
// buffers have grown.
struct Scratch {
    std::vector<Eigen::Vector3d> camera;  // vertices in the camera frame
    std::vector<detail::FixedPoint> screen;
    std::vector<std::uint8_t> inside;
    std::vector<detail::InverseDepthPlane> planes;  // per face
    std::vector<Eigen::Vector3d> normals;           // per face, camera frame
    std::vector<std::pair<int, int>> spans;         // per output row: the columns to visit
    detail::ZBuffer zbuffer;
};

}  // namespace

void Intrinsics::Validate() const {
    if (width < 1 || width > 8192) {
        throw InvalidArgument("intrinsics width " + std::to_string(width) + ": must be in 1..8192");
    }
    if (height < 1 || height > 8192) {
        throw InvalidArgument("intrinsics height " + std::to_string(height) +
                              ": must be in 1..8192");
    }
    const std::pair<double, const char*> focals[] = {{fx, "fx"}, {fy, "fy"}};
    for (const auto& [value, name] : focals) {
        if (!(value > 0.0 && value <= 100000.0)) {
            throw InvalidArgument(std::string("intrinsics ") + name + " " + Text(value) +
                                  ": must be finite, > 0 and <= 100000 pixels");
        }
    }
    const std::tuple<double, int, const char*> centres[] = {{cx, width, "cx"}, {cy, height, "cy"}};
    for (const auto& [value, size, name] : centres) {
        if (!(value >= -100000.0 && value <= static_cast<double>(size) + 100000.0)) {
            throw InvalidArgument(std::string("intrinsics ") + name + " " + Text(value) +
                                  ": must be finite and within 100000 pixels of the image");
        }
    }
}

Eigen::Matrix3d CameraToWorld(const Viewpoint& viewpoint) {
    if (!viewpoint.eye.allFinite() || !viewpoint.target.allFinite()) {
        throw InvalidArgument("viewpoint: eye and target must be finite");
    }
    const Eigen::Vector3d offset = viewpoint.target - viewpoint.eye;
    const double distance = offset.norm();
    if (!(distance > 0.0)) throw InvalidArgument("viewpoint: the eye is on the target");
    const Eigen::Vector3d forward = offset / distance;
    // Image up is world z, or world y when looking (nearly) straight down or up.
    Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
    if (right.norm() < 1e-9) right = forward.cross(Eigen::Vector3d::UnitY());
    right.normalize();
    const Eigen::Vector3d down = forward.cross(right);
    Eigen::Matrix3d rotation;
    rotation.col(0) = right;
    rotation.col(1) = down;
    rotation.col(2) = forward;
    return rotation;
}

void ViewpointRange::Validate() const {
    RequireFinite(min_elevation_deg, "viewpoint range min_elevation_deg");
    RequireFinite(max_elevation_deg, "viewpoint range max_elevation_deg");
    RequireFinite(min_distance, "viewpoint range min_distance");
    RequireFinite(max_distance, "viewpoint range max_distance");
    if (!(min_elevation_deg > 0.0 && min_elevation_deg <= max_elevation_deg &&
          max_elevation_deg <= 90.0)) {
        throw InvalidArgument("viewpoint range elevation " + Text(min_elevation_deg) + ":" +
                              Text(max_elevation_deg) +
                              " degrees: must be 0 < min <= max <= 90 (above the table)");
    }
    if (!(min_distance > 0.0 && min_distance <= max_distance && max_distance <= 100.0)) {
        throw InvalidArgument("viewpoint range distance " + Text(min_distance) + ":" +
                              Text(max_distance) + " m: must be 0 < min <= max <= 100");
    }
}

io::TriangleMesh PlaceOnTable(io::TriangleMesh mesh, double scale) {
    if (!(scale > 0.0) || !std::isfinite(scale)) {
        throw InvalidArgument("scale " + Text(scale) + ": must be finite and > 0");
    }
    if (mesh.empty() || mesh.vertices.empty()) {
        throw InvalidInput("PlaceOnTable: the mesh has no faces");
    }
    Eigen::Vector3d low = mesh.vertices[0].cast<double>();
    Eigen::Vector3d high = low;
    for (const auto& v : mesh.vertices) {
        low = low.cwiseMin(v.cast<double>());
        high = high.cwiseMax(v.cast<double>());
    }
    const Eigen::Vector3d origin(0.5 * (low.x() + high.x()), 0.5 * (low.y() + high.y()), low.z());
    for (auto& v : mesh.vertices) {
        const Eigen::Vector3f placed = ((v.cast<double>() - origin) * scale).cast<float>();
        if (!placed.allFinite()) {
            throw InvalidInput("PlaceOnTable: scale " + Text(scale) +
                               " makes the mesh's vertices overflow");
        }
        v = placed;
    }
    return mesh;
}

io::TriangleMesh YUpToZUp(io::TriangleMesh mesh) {
    for (auto& v : mesh.vertices) v = Eigen::Vector3f(v.x(), -v.z(), v.y());
    return mesh;
}

std::vector<Viewpoint> SampleViewpoints(const ViewpointRange& range, const Eigen::Vector3d& target,
                                        int count, std::uint64_t seed) {
    range.Validate();
    if (count < 0) {
        throw InvalidArgument("viewpoint count " + std::to_string(count) + ": must be >= 0");
    }
    if (!target.allFinite()) throw InvalidArgument("viewpoint target must be finite");
    Rng rng(seed);
    std::vector<Viewpoint> viewpoints(static_cast<std::size_t>(count));
    for (auto& viewpoint : viewpoints) {
        const double azimuth = 2.0 * std::numbers::pi * rng.Uniform();
        const double elevation =
            (range.min_elevation_deg +
             (range.max_elevation_deg - range.min_elevation_deg) * rng.Uniform()) *
            kDegree;
        const double distance =
            range.min_distance + (range.max_distance - range.min_distance) * rng.Uniform();
        const Eigen::Vector3d direction(std::cos(elevation) * std::cos(azimuth),
                                        std::cos(elevation) * std::sin(azimuth),
                                        std::sin(elevation));
        viewpoint.target = target;
        viewpoint.eye = target + distance * direction;
    }
    return viewpoints;
}

void NoiseParams::Validate() const {
    const std::pair<double, const char*> fields[] = {{axial_base, "axial_base"},
                                                     {axial_quadratic, "axial_quadratic"},
                                                     {axial_offset, "axial_offset"},
                                                     {axial_angle, "axial_angle"},
                                                     {lateral_base, "lateral_base"},
                                                     {lateral_angle, "lateral_angle"},
                                                     {max_lateral, "max_lateral"},
                                                     {baseline, "baseline"},
                                                     {disparity_step, "disparity_step"},
                                                     {dropout_start_deg, "dropout_start_deg"},
                                                     {dropout_end_deg, "dropout_end_deg"},
                                                     {min_depth, "min_depth"},
                                                     {max_depth, "max_depth"}};
    for (const auto& [value, name] : fields) {
        RequireFinite(value, (std::string("noise ") + name).c_str());
    }
    const std::pair<double, const char*> non_negative[] = {
        {axial_base, "axial_base"},       {axial_quadratic, "axial_quadratic"},
        {axial_angle, "axial_angle"},     {lateral_base, "lateral_base"},
        {lateral_angle, "lateral_angle"}, {disparity_step, "disparity_step"}};
    for (const auto& [value, name] : non_negative) {
        if (value < 0.0) {
            throw InvalidArgument(std::string("noise ") + name + " " + Text(value) +
                                  ": must be >= 0");
        }
    }
    if (!(baseline > 0.0)) {
        throw InvalidArgument("noise baseline " + Text(baseline) + ": must be > 0 metres");
    }
    if (!(max_lateral >= 0.0 && max_lateral <= 16.0)) {
        throw InvalidArgument("noise max_lateral " + Text(max_lateral) +
                              ": must be in [0, 16] pixels");
    }
    if (!(dropout_start_deg >= 0.0 && dropout_start_deg <= dropout_end_deg &&
          dropout_end_deg <= 90.0)) {
        throw InvalidArgument("noise dropout " + Text(dropout_start_deg) + ":" +
                              Text(dropout_end_deg) + " degrees: must be 0 <= start <= end <= 90");
    }
    if (!(min_depth >= 0.0 && min_depth < max_depth && max_depth <= 100.0)) {
        throw InvalidArgument("noise depth range " + Text(min_depth) + ":" + Text(max_depth) +
                              " m: must be 0 <= min < max <= 100");
    }
}

double NoiseParams::AxialSigma(double z, double theta) const {
    const double ratio = GrazingRatio(theta);
    return axial_base + axial_quadratic * (z - axial_offset) * (z - axial_offset) +
           (ratio > 0.0 ? axial_angle / std::sqrt(z) * ratio * ratio : 0.0);
}

double NoiseParams::LateralSigma(double theta) const {
    const double ratio = GrazingRatio(theta);
    return lateral_base + (ratio > 0.0 ? lateral_angle * ratio : 0.0);
}

double NoiseParams::DepthStep(double z, double fx) const {
    return z * z * disparity_step / (fx * baseline);
}

double NoiseParams::DropoutProbability(double theta) const {
    const double degrees = theta / kDegree;
    if (degrees <= dropout_start_deg) return 0.0;
    if (degrees >= dropout_end_deg) return 1.0;
    return (degrees - dropout_start_deg) / (dropout_end_deg - dropout_start_deg);
}

void RenderParams::Validate() const {
    intrinsics.Validate();
    noise.Validate();
}

DepthCamera::DepthCamera(const io::TriangleMesh& mesh, RenderParams params)
    : params_(std::move(params)) {
    params_.Validate();
    if (mesh.empty()) throw InvalidInput("depth camera: the mesh has no faces");
    const std::size_t n_faces = mesh.faces.size();
    if (!mesh.face_colours.empty() && mesh.face_colours.size() != n_faces) {
        throw InvalidInput("depth camera: " + std::to_string(mesh.face_colours.size()) +
                           " face colours for " + std::to_string(n_faces) + " faces");
    }
    if (mesh.face_uvs.size() != mesh.face_textures.size() ||
        (!mesh.face_textures.empty() && mesh.face_textures.size() != n_faces)) {
        throw InvalidInput("depth camera: texture coordinates or texture indices not one per face");
    }
    for (const std::int32_t texture : mesh.face_textures) {
        if (texture < -1 || texture >= static_cast<std::int32_t>(mesh.textures.size())) {
            throw InvalidInput("depth camera: face texture " + std::to_string(texture) +
                               " out of range");
        }
    }
    vertices_.reserve(mesh.vertices.size());
    for (const auto& v : mesh.vertices) {
        if (!v.allFinite()) throw InvalidInput("depth camera: the mesh has a non-finite vertex");
        vertices_.push_back(v.cast<double>());
    }
    faces_.reserve(n_faces);
    for (std::size_t f = 0; f < n_faces; ++f) {
        const auto& corners = mesh.faces[f];
        for (const std::uint32_t corner : corners) {
            if (corner >= vertices_.size()) {
                throw InvalidInput("depth camera: face " + std::to_string(f) + " has vertex " +
                                   std::to_string(corner) + " of " +
                                   std::to_string(vertices_.size()));
            }
        }
        const Eigen::Vector3d& a = vertices_[corners[0]];
        const Eigen::Vector3d normal = (vertices_[corners[1]] - a).cross(vertices_[corners[2]] - a);
        const double norm = normal.norm();
        // A triangle of no area covers no pixel centre; neither does one whose normal is lost
        // to rounding.
        if (!(norm > 0.0) || !std::isfinite(norm)) continue;
        faces_.push_back({corners, static_cast<std::uint32_t>(f), normal / norm});
    }
    if (faces_.empty()) throw InvalidInput("depth camera: every face of the mesh has zero area");
    if (params_.colour) colour_source_ = mesh;
}

io::PointCloud DepthCamera::Render(const Viewpoint& viewpoint, std::uint64_t seed) const {
    const Eigen::Matrix3d camera_to_world = CameraToWorld(viewpoint);
    const Eigen::Vector3d& eye = viewpoint.eye;
    if (!(eye.z() > 0.0)) {
        throw InvalidArgument("viewpoint: eye z " + Text(eye.z()) +
                              ": the camera must be above the table (z > 0)");
    }
    const Eigen::Matrix3d world_to_camera = camera_to_world.transpose();
    const Intrinsics& in = params_.intrinsics;
    const NoiseParams& noise = params_.noise;

    io::PointCloud cloud;
    cloud.sensor_origin = eye.cast<float>();
    cloud.sensor_orientation = Eigen::Quaterniond(camera_to_world).normalized().cast<float>();
    cloud.height = 1;

    thread_local Scratch scratch;
    const detail::Projector projector(in);

    // The vertices in the camera frame, projected where they can be.
    const std::size_t n_vertices = vertices_.size();
    scratch.camera.resize(n_vertices);
    scratch.screen.resize(n_vertices);
    scratch.inside.resize(n_vertices);
    bool all_inside = true;
    std::int64_t min_x = std::numeric_limits<std::int64_t>::max();
    std::int64_t max_x = std::numeric_limits<std::int64_t>::min();
    std::int64_t min_y = min_x;
    std::int64_t max_y = max_x;
    for (std::size_t i = 0; i < n_vertices; ++i) {
        const Eigen::Vector3d p = world_to_camera * (vertices_[i] - eye);
        scratch.camera[i] = p;
        const bool inside = projector.Inside(p);
        scratch.inside[i] = inside ? 1 : 0;
        if (!inside) {
            all_inside = false;
            continue;
        }
        const detail::FixedPoint s = projector.Project(p);
        scratch.screen[i] = s;
        min_x = std::min(min_x, s.x);
        max_x = std::max(max_x, s.x);
        min_y = std::min(min_y, s.y);
        max_y = std::max(max_y, s.y);
    }
    // The z-buffer spans the mesh's projected bounds (or the whole image when part of the mesh
    // is clipped and its pieces' bounds are not known beforehand).
    detail::Window window{0, 0, in.width, in.height};
    if (all_inside) {
        const auto clamp_col = [&](std::int64_t c) {
            return static_cast<int>(std::clamp<std::int64_t>(c, 0, in.width));
        };
        const auto clamp_row = [&](std::int64_t r) {
            return static_cast<int>(std::clamp<std::int64_t>(r, 0, in.height));
        };
        const int col0 = clamp_col(min_x / detail::kSubpixel - 1);
        const int col1 = clamp_col(max_x / detail::kSubpixel + 2);
        const int row0 = clamp_row(min_y / detail::kSubpixel - 1);
        const int row1 = clamp_row(max_y / detail::kSubpixel + 2);
        window = {col0, row0, col1 - col0, row1 - row0};
    }
    if (window.empty()) return cloud;
    detail::ZBuffer& zbuffer = scratch.zbuffer;
    zbuffer.Reset(window);

    const std::size_t n_faces = faces_.size();
    scratch.planes.resize(n_faces);
    scratch.normals.resize(n_faces);
    for (std::size_t f = 0; f < n_faces; ++f) {
        const Face& face = faces_[f];
        const Eigen::Vector3d normal = world_to_camera * face.normal;
        scratch.normals[f] = normal;
        const auto& c = face.corners;
        const Eigen::Vector3d& p0 = scratch.camera[c[0]];
        // The plane n . X = d through the eye's rays X = z ((u - cx) / fx, (v - cy) / fy, 1):
        // 1/z = (n.x (u - cx) / fx + n.y (v - cy) / fy + n.z) / d.
        const double d = normal.dot(p0);
        if (!(std::abs(d) > 1e-12)) continue;  // a plane through the eye: seen edge-on
        detail::InverseDepthPlane plane;
        plane.a = normal.x() / (in.fx * d);
        plane.b = normal.y() / (in.fy * d);
        plane.c = (normal.z() - normal.x() * in.cx / in.fx - normal.y() * in.cy / in.fy) / d;
        scratch.planes[f] = plane;
        const auto id = static_cast<std::int32_t>(f);
        if (scratch.inside[c[0]] && scratch.inside[c[1]] && scratch.inside[c[2]]) {
            zbuffer.Draw({scratch.screen[c[0]], scratch.screen[c[1]], scratch.screen[c[2]]}, plane,
                         id);
        } else {
            const Eigen::Vector3d& p1 = scratch.camera[c[1]];
            const Eigen::Vector3d& p2 = scratch.camera[c[2]];
            if (p0.z() <= 0.0 && p1.z() <= 0.0 && p2.z() <= 0.0) continue;  // behind
            projector.DrawClipped({p0, p1, p2}, plane, id, zbuffer);
        }
    }

    const detail::Window covered = zbuffer.Covered();
    if (covered.empty()) return cloud;
    // With lateral noise a pixel up to max_lateral away from the mesh may measure it: per row,
    // the columns within `margin` of a covered pixel in the rows within `margin`. Pixels outside
    // draw nothing.
    const int margin = noise.enabled ? static_cast<int>(std::ceil(noise.max_lateral)) : 0;
    const int row_begin = std::max(covered.row0 - margin, 0);
    const int row_end = std::min(covered.row0 + covered.rows + margin, in.height);
    std::size_t capacity = 0;
    std::vector<std::pair<int, int>>& spans = scratch.spans;
    spans.assign(static_cast<std::size_t>(row_end - row_begin), {1, 0});
    for (int row = row_begin; row < row_end; ++row) {
        int first = std::numeric_limits<int>::max();
        int last = std::numeric_limits<int>::min();
        for (int r = row - margin; r <= row + margin; ++r) {
            const auto [f, l] = zbuffer.RowSpan(r);
            if (f > l) continue;
            first = std::min(first, f);
            last = std::max(last, l);
        }
        if (first > last) continue;
        const std::pair<int, int> span{std::max(first - margin, 0),
                                       std::min(last + margin, in.width - 1)};
        spans[static_cast<std::size_t>(row - row_begin)] = span;
        capacity += static_cast<std::size_t>(span.second - span.first + 1);
    }
    cloud.points.reserve(capacity);
    cloud.pixel.reserve(capacity);
    cloud.image_coords.reserve(capacity);
    if (params_.colour) cloud.colours.reserve(capacity);

    detail::Gaussian random(seed);
    const double fx_baseline = in.fx * noise.baseline;
    const bool quantise = noise.disparity_step > 0.0;
    // The ray through image point (u, v), camera frame, z = 1.
    const double inverse_fx = 1.0 / in.fx;
    const double inverse_fy = 1.0 / in.fy;
    const auto ray = [&](double u, double v) {
        return Eigen::Vector3d((u - in.cx) * inverse_fx, (v - in.cy) * inverse_fy, 1.0);
    };
    // The angle between a face's normal (camera frame) and the unit ray `direction`.
    const auto angle = [&](std::int32_t face, const Eigen::Vector3d& direction) {
        const double cosine =
            std::abs(scratch.normals[static_cast<std::size_t>(face)].dot(direction));
        return std::acos(std::min(cosine, 1.0));
    };

    for (int row = row_begin; row < row_end; ++row) {
        const auto [span_first, span_last] = spans[static_cast<std::size_t>(row - row_begin)];
        for (int col = span_first; col <= span_last; ++col) {
            double u = col;
            double v = row;
            std::int32_t face = zbuffer.FaceAt(col, row);
            double theta = 0.0;  // between the pixel's ray and the measured face's normal
            if (noise.enabled) {
                const Eigen::Vector3d direction = ray(u, v).normalized();
                const std::int32_t own = face;
                const double own_theta = own >= 0 ? angle(own, direction) : 0.0;
                const double sigma = std::min(noise.LateralSigma(own_theta), noise.max_lateral);
                const double du =
                    std::clamp(sigma * random.Next(), -noise.max_lateral, noise.max_lateral);
                const double dv =
                    std::clamp(sigma * random.Next(), -noise.max_lateral, noise.max_lateral);
                u += du;
                v += dv;
                face = zbuffer.FaceAt(static_cast<int>(std::floor(u + 0.5)),
                                      static_cast<int>(std::floor(v + 0.5)));
                if (face >= 0) theta = face == own ? own_theta : angle(face, direction);
            }
            if (face < 0) continue;
            const auto f = static_cast<std::size_t>(face);
            const double inverse = scratch.planes[f].At(u, v);
            if (!(inverse > 0.0)) continue;
            double z = 1.0 / inverse;
            const Eigen::Vector3d hit = eye + camera_to_world * (z * ray(u, v));
            if (hit.z() < -kTableTolerance) continue;  // under the table top

            if (noise.enabled) {
                const double p_drop = noise.DropoutProbability(theta);
                if (p_drop > 0.0 && random.Uniform() < p_drop) continue;
                const double sigma_z = noise.AxialSigma(z, theta);
                const double step = quantise ? noise.DepthStep(z, in.fx) : 0.0;
                const double variance = sigma_z * sigma_z - step * step / 12.0;
                const double sigma = variance > 0.0 ? std::sqrt(variance) : 0.0;
                z += sigma * random.Next();
                if (quantise) {
                    const double disparity = fx_baseline / z;
                    if (!(disparity > 0.0)) continue;
                    const double steps = std::round(disparity / noise.disparity_step);
                    if (!(steps > 0.0)) continue;
                    z = fx_baseline / (steps * noise.disparity_step);
                }
                if (!(z >= noise.min_depth && z <= noise.max_depth)) continue;
            }

            const Eigen::Vector3d point = eye + camera_to_world * (z * ray(col, row));
            cloud.points.push_back(point.cast<float>());
            cloud.pixel.push_back(row * in.width + col);
            cloud.image_coords.emplace_back(col, row);
            if (params_.colour) {
                // Barycentric coordinates of the hit in the face's own corner order.
                const Face& mesh_face = faces_[f];
                const Eigen::Vector3d& a = vertices_[mesh_face.corners[0]];
                const Eigen::Vector3d e1 = vertices_[mesh_face.corners[1]] - a;
                const Eigen::Vector3d e2 = vertices_[mesh_face.corners[2]] - a;
                const Eigen::Vector3d q = hit - a;
                const double d11 = e1.dot(e1);
                const double d12 = e1.dot(e2);
                const double d22 = e2.dot(e2);
                const double q1 = q.dot(e1);
                const double q2 = q.dot(e2);
                const double det = d11 * d22 - d12 * d12;
                double b1 = det > 0.0 ? (d22 * q1 - d12 * q2) / det : 0.0;
                double b2 = det > 0.0 ? (d11 * q2 - d12 * q1) / det : 0.0;
                // Snapping and lateral samples may fall a hair outside the triangle.
                b1 = std::clamp(b1, 0.0, 1.0);
                b2 = std::clamp(b2, 0.0, 1.0 - b1);
                cloud.colours.push_back(colour_source_.ColourAt(
                    mesh_face.mesh_face, static_cast<float>(b1), static_cast<float>(b2)));
            }
        }
    }
    cloud.width = static_cast<int>(cloud.points.size());
    return cloud;
}

io::PointCloud RenderView(const io::TriangleMesh& mesh, const Viewpoint& viewpoint,
                          const RenderParams& params, std::uint64_t seed) {
    return DepthCamera(mesh, params).Render(viewpoint, seed);
}

}  // namespace oe3d::camera
