// The virtual depth camera (camera/depth_camera.h): oe3d.DepthCamera, oe3d.render_view and
// oe3d.sample_viewpoints. Views are oe3d.Cloud objects (their points and colours NumPy views),
// so that a rendered view goes straight to Agent.teach or Cloud.save.
#include <cmath>
#include <cstring>
#include <memory>

#include "bindings.h"
#include "oe3d/camera/depth_camera.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/io/mesh.h"

namespace oe3d::python {
namespace {

using namespace pybind11::literals;

// The NoiseParams fields a `noise` dictionary may set, by their C++ names.
const std::vector<std::pair<const char*, double camera::NoiseParams::*>>& NoiseFields() {
    static const std::vector<std::pair<const char*, double camera::NoiseParams::*>> fields = {
        {"axial_base", &camera::NoiseParams::axial_base},
        {"axial_quadratic", &camera::NoiseParams::axial_quadratic},
        {"axial_offset", &camera::NoiseParams::axial_offset},
        {"axial_angle", &camera::NoiseParams::axial_angle},
        {"lateral_base", &camera::NoiseParams::lateral_base},
        {"lateral_angle", &camera::NoiseParams::lateral_angle},
        {"max_lateral", &camera::NoiseParams::max_lateral},
        {"baseline", &camera::NoiseParams::baseline},
        {"disparity_step", &camera::NoiseParams::disparity_step},
        {"dropout_start_deg", &camera::NoiseParams::dropout_start_deg},
        {"dropout_end_deg", &camera::NoiseParams::dropout_end_deg},
        {"min_depth", &camera::NoiseParams::min_depth},
        {"max_depth", &camera::NoiseParams::max_depth}};
    return fields;
}

// noise: True (the defaults), False (an ideal camera) or a dict of NoiseFields() (noise on).
camera::NoiseParams NoiseFrom(py::handle noise) {
    camera::NoiseParams params;
    if (py::isinstance<py::bool_>(noise)) {
        params.enabled = noise.cast<bool>();
        return params;
    }
    if (!py::isinstance<py::dict>(noise)) {
        throw py::type_error("noise: expected True, False or a dict of noise parameters");
    }
    for (const auto& [key, value] : noise.cast<py::dict>()) {
        const std::string name = py::str(key).cast<std::string>();
        if (name == "enabled") {
            params.enabled = value.cast<bool>();
            continue;
        }
        bool known = false;
        for (const auto& [field, member] : NoiseFields()) {
            if (name == field) {
                params.*member = value.cast<double>();
                known = true;
            }
        }
        if (!known) {
            std::string names = "enabled";
            for (const auto& field : NoiseFields()) names += std::string(", ") + field.first;
            throw py::type_error("noise: unknown parameter '" + name + "'; known: " + names);
        }
    }
    return params;
}

Eigen::Vector3d Point3(py::handle value, const char* what) {
    const auto v = value.cast<std::vector<double>>();
    if (v.size() != 3) throw InvalidInput(std::string(what) + ": expected 3 numbers");
    return {v[0], v[1], v[2]};
}

// A mesh from (vertices, faces[, face_colours]) arrays: vertices (V, 3) float32/float64, faces
// (F, 3) integers in [0, V), face_colours (F, 3) uint8.
io::TriangleMesh MeshFromArrays(const py::tuple& arrays) {
    if (arrays.size() != 2 && arrays.size() != 3) {
        throw py::type_error("mesh: expected a path or (vertices, faces[, face_colours])");
    }
    const py::array vertices = py::module_::import("numpy").attr("asarray")(arrays[0]);
    const py::array faces = py::module_::import("numpy").attr("asarray")(arrays[1]);
    if (vertices.dtype().kind() != 'f') {
        throw py::type_error("mesh vertices: expected float32 or float64");
    }
    if (faces.dtype().kind() != 'i' && faces.dtype().kind() != 'u') {
        throw py::type_error("mesh faces: expected integers");
    }
    if (vertices.ndim() != 2 || vertices.shape(1) != 3) {
        throw InvalidInput("mesh vertices: expected shape (V, 3)");
    }
    if (faces.ndim() != 2 || faces.shape(1) != 3) {
        throw InvalidInput("mesh faces: expected shape (F, 3)");
    }
    io::TriangleMesh mesh;
    const auto v = py::array_t<double, py::array::forcecast>(vertices).unchecked<2>();
    for (py::ssize_t i = 0; i < v.shape(0); ++i) {
        mesh.vertices.emplace_back(static_cast<float>(v(i, 0)), static_cast<float>(v(i, 1)),
                                   static_cast<float>(v(i, 2)));
    }
    const auto f = py::array_t<std::int64_t, py::array::forcecast>(faces).unchecked<2>();
    for (py::ssize_t i = 0; i < f.shape(0); ++i) {
        std::array<std::uint32_t, 3> face{};
        for (int k = 0; k < 3; ++k) {
            const std::int64_t index = f(i, k);
            if (index < 0 || index >= v.shape(0)) {
                throw InvalidInput("mesh faces: face " + std::to_string(i) + " has vertex " +
                                   std::to_string(index) + " of " + std::to_string(v.shape(0)));
            }
            face[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(index);
        }
        mesh.faces.push_back(face);
    }
    if (arrays.size() == 3 && !arrays[2].is_none()) {
        const py::array colours = py::module_::import("numpy").attr("asarray")(arrays[2]);
        if (colours.dtype().kind() != 'u' || colours.itemsize() != 1) {
            throw py::type_error("mesh face_colours: expected uint8");
        }
        if (colours.ndim() != 2 || colours.shape(1) != 3 || colours.shape(0) != f.shape(0)) {
            throw InvalidInput("mesh face_colours: expected shape (F, 3), one RGB per face");
        }
        const auto c = py::array_t<std::uint8_t>(colours).unchecked<2>();
        for (py::ssize_t i = 0; i < c.shape(0); ++i) {
            mesh.face_colours.push_back({c(i, 0), c(i, 1), c(i, 2)});
        }
    }
    return mesh;
}

// What DepthCamera and render_view take: the mesh and how to place it, the camera.
struct CameraSpec {
    std::optional<std::filesystem::path> path;
    io::TriangleMesh mesh;
    std::optional<double> scale;
    std::string up;
    camera::RenderParams params;
    bool cx_given = false;
    bool cy_given = false;
};

CameraSpec Inspect(py::handle mesh, py::handle scale, const std::string& up, py::handle noise,
                   bool colour, int width, int height, double fx, double fy, py::handle cx,
                   py::handle cy) {
    CameraSpec spec;
    if (IsPath(mesh)) {
        spec.path = ToPath(mesh);
    } else if (py::isinstance<py::tuple>(mesh) || py::isinstance<py::list>(mesh)) {
        spec.mesh = MeshFromArrays(py::tuple(py::reinterpret_borrow<py::object>(mesh)));
    } else {
        throw py::type_error(
            "mesh: expected a .obj/.ply path or (vertices, faces[, face_colours])");
    }
    if (!scale.is_none()) spec.scale = scale.cast<double>();
    if (up != "z" && up != "y") throw InvalidArgument("up '" + up + "': must be 'z' or 'y'");
    spec.up = up;
    spec.params.noise = NoiseFrom(noise);
    spec.params.colour = colour;
    auto& in = spec.params.intrinsics;
    in.width = width;
    in.height = height;
    in.fx = fx;
    in.fy = fy;
    in.cx = cx.is_none() ? width / 2.0 : cx.cast<double>();
    in.cy = cy.is_none() ? height / 2.0 : cy.cast<double>();
    return spec;
}

// A depth camera with the mesh it was built from (for `centre`).
class PyDepthCamera {
  public:
    // Without the GIL: loads, turns and places the mesh, builds the camera.
    explicit PyDepthCamera(CameraSpec spec) {
        spec.params.Validate();
        io::TriangleMesh mesh = spec.path ? io::LoadMesh(*spec.path) : std::move(spec.mesh);
        if (spec.up == "y") mesh = camera::YUpToZUp(std::move(mesh));
        if (spec.scale) mesh = camera::PlaceOnTable(std::move(mesh), *spec.scale);
        camera_ = std::make_unique<camera::DepthCamera>(mesh, spec.params);
        const auto [low, high] = mesh.Bounds();
        centre_ = (0.5 * (low + high)).cast<double>();
    }

    const camera::DepthCamera& camera() const { return *camera_; }
    const Eigen::Vector3d& centre() const { return centre_; }

  private:
    std::unique_ptr<camera::DepthCamera> camera_;
    Eigen::Vector3d centre_;
};

py::object ViewResult(io::PointCloud cloud, bool pixels) {
    if (!pixels) return py::cast(std::move(cloud));
    py::array_t<std::int32_t> indices(static_cast<py::ssize_t>(cloud.pixel.size()));
    if (!cloud.pixel.empty()) {
        std::memcpy(indices.mutable_data(), cloud.pixel.data(),
                    cloud.pixel.size() * sizeof(std::int32_t));
    }
    return py::make_tuple(py::cast(std::move(cloud)), indices);
}

const char* kCameraDoc = R"doc(
DepthCamera(mesh, *, scale=None, up="z", noise=True, colour=True, width=640, height=480,
            fx=570.3, fy=570.3, cx=None, cy=None)

A virtual Kinect looking at a mesh resting on a table (the plane z = 0, world z up), holding
the mesh's per-face data so that many views are cheap (camera::DepthCamera; docs/camera.md).

mesh: a .obj (with its .mtl and textures) or .ply path, or a tuple (vertices, faces[,
face_colours]): an (V, 3) float array, an (F, 3) integer array of vertex indices, an (F, 3)
uint8 array. scale: None to use the mesh as given (metres, z up, resting on the table), or
the metres per model unit: the mesh is then turned z-up (up="y": (x, y, z) -> (x, -z, y)),
scaled, centred over the origin and set on the table, as `oe3d render` does. noise: True
(the Kinect model: lateral and axial noise, disparity quantisation, grazing-angle dropout,
0.4-5 m range), False (an ideal camera) or a dict of noise parameters (camera::NoiseParams'
names, e.g. {"disparity_step": 0.0}). colour: colours from the mesh (grey without). cx, cy:
the principal point, default the image centre.

The GIL is released while it loads, builds and renders; one camera may render on many Python
threads at once.
)doc";

}  // namespace

void BindCamera(py::module_& m) {
    py::class_<PyDepthCamera>(m, "DepthCamera", kCameraDoc)
        .def(py::init([](py::handle mesh, py::handle scale, const std::string& up, py::handle noise,
                         bool colour, int width, int height, double fx, double fy, py::handle cx,
                         py::handle cy) {
                 CameraSpec spec =
                     Inspect(mesh, scale, up, noise, colour, width, height, fx, fy, cx, cy);
                 py::gil_scoped_release release;
                 return std::make_unique<PyDepthCamera>(std::move(spec));
             }),
             "mesh"_a, py::kw_only(), "scale"_a = py::none(), "up"_a = "z", "noise"_a = true,
             "colour"_a = true, "width"_a = 640, "height"_a = 480, "fx"_a = 570.3, "fy"_a = 570.3,
             "cx"_a = py::none(), "cy"_a = py::none())
        .def(
            "render",
            [](const PyDepthCamera& self, py::handle eye, py::handle target, std::uint64_t seed,
               bool pixels) {
                const camera::Viewpoint viewpoint{Point3(eye, "eye"), Point3(target, "target")};
                io::PointCloud cloud;
                {
                    py::gil_scoped_release release;
                    cloud = self.camera().Render(viewpoint, seed);
                }
                return ViewResult(std::move(cloud), pixels);
            },
            "eye"_a, "target"_a = py::make_tuple(0.0, 0.0, 0.0), "seed"_a = 0, "pixels"_a = false,
            R"doc(
render(eye, target=(0, 0, 0), seed=0, pixels=False) -> Cloud, or (Cloud, pixels)

The view from `eye` (x, y, z, metres, above the table) looking at `target`, noise drawn from
`seed` (the same seed, the same cloud bit for bit): an oe3d.Cloud of the points the camera
measures on the mesh, in world coordinates, with sensor_origin the eye. With pixels=True also
an (N,) int32 array: each point's pixel, row * width + col. An empty Cloud when the mesh is
not seen; oe3d.InvalidArgument for an eye on the target or at or below the table.
)doc")
        .def(
            "render_views",
            [](const PyDepthCamera& self, py::handle eyes, py::handle targets, py::handle seeds,
               int threads) {
                const auto eye_array = py::array_t<double, py::array::forcecast>(
                                           py::module_::import("numpy").attr("asarray")(eyes))
                                           .unchecked();
                if (eye_array.ndim() != 2 || eye_array.shape(1) != 3) {
                    throw InvalidInput("render_views eyes: expected shape (N, 3)");
                }
                const py::ssize_t n = eye_array.shape(0);
                std::vector<camera::Viewpoint> viewpoints(static_cast<std::size_t>(n));
                for (py::ssize_t i = 0; i < n; ++i) {
                    viewpoints[static_cast<std::size_t>(i)].eye =
                        Eigen::Vector3d(eye_array(i, 0), eye_array(i, 1), eye_array(i, 2));
                    viewpoints[static_cast<std::size_t>(i)].target = self.centre();
                }
                if (!targets.is_none()) {
                    const Eigen::Vector3d target = Point3(targets, "target");
                    for (auto& v : viewpoints) v.target = target;
                }
                const auto seed_list = seeds.cast<std::vector<std::uint64_t>>();
                if (seed_list.size() != viewpoints.size()) {
                    throw InvalidInput("render_views: " + std::to_string(seed_list.size()) +
                                       " seeds for " + std::to_string(n) + " eyes");
                }
                if (threads < 0 || threads > 1024) {
                    throw InvalidArgument("render_views threads: must be in 0..1024");
                }
                std::vector<io::PointCloud> clouds(viewpoints.size());
                {
                    py::gil_scoped_release release;
                    ParallelForDynamic(viewpoints.size(), threads, [&](std::size_t i) {
                        clouds[i] = self.camera().Render(viewpoints[i], seed_list[i]);
                    });
                }
                py::list views;
                for (auto& cloud : clouds) views.append(py::cast(std::move(cloud)));
                return views;
            },
            "eyes"_a, "target"_a = py::none(), py::kw_only(), "seeds"_a, "threads"_a = 0,
            R"doc(
render_views(eyes, target=None, *, seeds, threads=0) -> list of Cloud

Many views at once, in parallel on `threads` threads (0 = every core) without the GIL: eyes
an (N, 3) array (e.g. sample_viewpoints' result), all looking at `target` (default: the
centre of the mesh's bounding box), view i with noise seed seeds[i]. The same views as
render() one by one, whatever the thread count.
)doc")
        .def_property_readonly(
            "centre",
            [](const PyDepthCamera& self) {
                return py::make_tuple(self.centre().x(), self.centre().y(), self.centre().z());
            },
            "The centre of the (placed) mesh's bounding box: where views look by default.")
        .def_property_readonly(
            "triangles", [](const PyDepthCamera& self) { return self.camera().triangles(); },
            "The mesh's triangles of non-zero area.");

    m.def(
        "render_view",
        [](py::handle mesh, py::handle eye, py::handle target, std::uint64_t seed, py::handle scale,
           const std::string& up, py::handle noise, bool colour, int width, int height, double fx,
           double fy, py::handle cx, py::handle cy, bool pixels) {
            CameraSpec spec =
                Inspect(mesh, scale, up, noise, colour, width, height, fx, fy, cx, cy);
            const camera::Viewpoint viewpoint{Point3(eye, "eye"), Point3(target, "target")};
            io::PointCloud cloud;
            {
                py::gil_scoped_release release;
                cloud = PyDepthCamera(std::move(spec)).camera().Render(viewpoint, seed);
            }
            return ViewResult(std::move(cloud), pixels);
        },
        "mesh"_a, "eye"_a, "target"_a = py::make_tuple(0.0, 0.0, 0.0), "seed"_a = 0, py::kw_only(),
        "scale"_a = py::none(), "up"_a = "z", "noise"_a = true, "colour"_a = true, "width"_a = 640,
        "height"_a = 480, "fx"_a = 570.3, "fy"_a = 570.3, "cx"_a = py::none(), "cy"_a = py::none(),
        "pixels"_a = false, R"doc(
render_view(mesh, eye, target=(0, 0, 0), seed=0, *, scale=None, up="z", noise=True,
            colour=True, width=640, height=480, fx=570.3, fy=570.3, cx=None, cy=None,
            pixels=False) -> Cloud, or (Cloud, pixels)

One view: DepthCamera(mesh, ...).render(eye, target, seed, pixels). For many views of one
mesh build the DepthCamera once.
)doc");

    m.def(
        "sample_viewpoints",
        [](int count, std::uint64_t seed, py::handle target, std::pair<double, double> elevation,
           std::pair<double, double> distance) {
            camera::ViewpointRange range;
            range.min_elevation_deg = elevation.first;
            range.max_elevation_deg = elevation.second;
            range.min_distance = distance.first;
            range.max_distance = distance.second;
            const auto viewpoints =
                camera::SampleViewpoints(range, Point3(target, "target"), count, seed);
            py::array_t<double> eyes(
                {static_cast<py::ssize_t>(viewpoints.size()), static_cast<py::ssize_t>(3)});
            auto out = eyes.mutable_unchecked<2>();
            for (std::size_t i = 0; i < viewpoints.size(); ++i) {
                for (int d = 0; d < 3; ++d) {
                    out(static_cast<py::ssize_t>(i), d) = viewpoints[i].eye[d];
                }
            }
            return eyes;
        },
        "count"_a, "seed"_a, py::kw_only(), "target"_a = py::make_tuple(0.0, 0.0, 0.0),
        "elevation"_a = std::pair{15.0, 75.0}, "distance"_a = std::pair{0.6, 1.5}, R"doc(
sample_viewpoints(count, seed, *, target=(0, 0, 0), elevation=(15, 75), distance=(0.6, 1.5))
    -> (count, 3) float64 array of eyes

Seeded camera positions around `target` (camera::SampleViewpoints): azimuth uniform,
elevation (degrees above the table) and distance (metres) uniform in their ranges.
)doc");
}

}  // namespace oe3d::python
