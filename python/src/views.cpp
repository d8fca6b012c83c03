// Clouds and features: oe3d.Cloud (io::PointCloud), oe3d.Features (features::ViewFeatures),
// load_cloud, extract_features, and the conversion of whatever a caller gives as a view.
#include <cmath>
#include <cstring>

#include "bindings.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/io/pcd.h"

namespace oe3d::python {
namespace {

using namespace pybind11::literals;

std::string TypeName(py::handle value) {
    return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

std::string ShapeText(const py::array& array) {
    std::string text = "(";
    for (py::ssize_t d = 0; d < array.ndim(); ++d) {
        text += (d > 0 ? ", " : "") + std::to_string(array.shape(d));
    }
    return text + (array.ndim() == 1 ? ",)" : ")");
}

std::string DtypeText(const py::array& array) { return py::str(array.dtype()).cast<std::string>(); }

// The array itself when `value` is one, else numpy.asarray(value) (lists, buffers).
py::array AsArray(py::handle value, std::string_view what) {
    if (py::isinstance<py::array>(value)) return py::reinterpret_borrow<py::array>(value);
    try {
        return py::module_::import("numpy").attr("asarray")(value);
    } catch (const py::error_already_set&) {
        throw py::type_error(std::string(what) + ": expected an array, got " + TypeName(value));
    }
}

// A read-only NumPy view of `count` rows of `cols` T at `data`, kept alive by `owner`.
template <typename T>
py::array View(py::handle owner, const T* data, py::ssize_t rows, py::ssize_t cols) {
    py::array array;
    if (cols < 0) {
        array = py::array(py::dtype::of<T>(), {rows}, {static_cast<py::ssize_t>(sizeof(T))}, data,
                          owner);
    } else {
        array = py::array(
            py::dtype::of<T>(), {rows, cols},
            {static_cast<py::ssize_t>(sizeof(T)) * cols, static_cast<py::ssize_t>(sizeof(T))}, data,
            owner);
    }
    array.attr("setflags")("write"_a = false);
    return array;
}

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
static_assert(sizeof(std::array<std::uint8_t, 3>) == 3);

py::object FeatureMatrixView(py::handle owner, const FeatureMatrix& matrix) {
    return View<float>(owner, matrix.data(), matrix.rows(), matrix.cols());
}

py::object VectorView(py::handle owner, const Vector& vector) {
    if (vector.size() == 0) return py::none();
    return View<float>(owner, vector.data(), vector.size(), -1);
}

bool IsOpen3d(py::handle value) {
    return py::hasattr(value, "points") && py::hasattr(value, "has_colors") &&
           py::hasattr(value, "colors");
}

std::string CloudRepr(const io::PointCloud& cloud) {
    std::string text = "oe3d.Cloud(" + std::to_string(cloud.size()) + " points";
    if (cloud.has_colour()) text += ", colours";
    if (cloud.has_normals()) text += ", normals";
    if (cloud.organized()) {
        text += ", organized " + std::to_string(cloud.width) + "x" + std::to_string(cloud.height);
    }
    return text + ")";
}

}  // namespace

bool IsPath(py::handle value) {
    if (py::isinstance<py::str>(value)) return true;
    const py::object path_like = py::module_::import("os").attr("PathLike");
    return py::isinstance(value, path_like);
}

std::filesystem::path ToPath(py::handle value) {
    return py::str(py::module_::import("os").attr("fspath")(value)).cast<std::string>();
}

io::PointCloud CloudFromArrays(py::handle points_value, py::handle colours_value,
                               std::string_view what) {
    const std::string name(what);
    const py::array points = AsArray(points_value, name + " points");
    const char kind = points.dtype().kind();
    if (kind != 'f' || (points.itemsize() != 4 && points.itemsize() != 8)) {
        throw py::type_error(name + " points: dtype " + DtypeText(points) +
                             "; expected float32 or float64");
    }
    if (points.ndim() != 2 || points.shape(1) != 3) {
        throw InvalidInput(name + " points: shape " + ShapeText(points) + "; expected (N, 3)");
    }
    const auto n = points.shape(0);
    std::optional<py::array> colours;
    if (!colours_value.is_none()) {
        colours = AsArray(colours_value, name + " colours");
        if (colours->dtype().kind() != 'u' || colours->itemsize() != 1) {
            throw py::type_error(name + " colours: dtype " + DtypeText(*colours) +
                                 "; expected uint8 (0 to 255 per channel)");
        }
        if (colours->ndim() != 2 || colours->shape(1) != 3 || colours->shape(0) != n) {
            throw InvalidInput(name + " colours: shape " + ShapeText(*colours) + "; expected (" +
                               std::to_string(n) + ", 3), one RGB per point");
        }
    }
    io::PointCloud cloud;
    cloud.points.reserve(static_cast<std::size_t>(n));
    if (colours) cloud.colours.reserve(static_cast<std::size_t>(n));
    std::vector<std::array<std::uint8_t, 3>> rgb;
    if (colours) {
        const auto values = py::array_t<std::uint8_t>(*colours).unchecked<2>();
        rgb.resize(static_cast<std::size_t>(n));
        for (py::ssize_t i = 0; i < n; ++i) {
            rgb[static_cast<std::size_t>(i)] = {values(i, 0), values(i, 1), values(i, 2)};
        }
    }
    const auto add_points = [&](const auto& xyz) {
        for (py::ssize_t i = 0; i < n; ++i) {
            // As the readers: converted to float, then a point with a non-finite coordinate
            // is dropped (with its colour).
            const Eigen::Vector3f p(static_cast<float>(xyz(i, 0)), static_cast<float>(xyz(i, 1)),
                                    static_cast<float>(xyz(i, 2)));
            if (!p.allFinite()) continue;
            cloud.points.push_back(p);
            if (colours) cloud.colours.push_back(rgb[static_cast<std::size_t>(i)]);
        }
    };
    if (points.itemsize() == 4) {
        add_points(py::array_t<float>(points).unchecked<2>());
    } else {
        add_points(py::array_t<double>(points).unchecked<2>());
    }
    cloud.width = static_cast<int>(cloud.points.size());
    cloud.height = 1;
    return cloud;
}

io::PointCloud CloudFromOpen3d(py::handle value, std::string_view what) {
    const py::object numpy = py::module_::import("numpy");
    py::object colours = py::none();
    if (value.attr("has_colors")().cast<bool>()) {
        // Open3D holds colours as float64 in [0, 1], read from files as byte / 255.
        const py::object scaled = numpy.attr("rint")(
            numpy.attr("clip")(numpy.attr("asarray")(value.attr("colors")), 0.0, 1.0) *
            py::float_(255.0));
        colours = scaled.attr("astype")(numpy.attr("uint8"));
    }
    return CloudFromArrays(numpy.attr("asarray")(value.attr("points")), colours, what);
}

PendingView InspectView(py::handle item, PendingViews& into) {
    PendingView view;
    if (py::isinstance<features::ViewFeatures>(item)) {
        view.ready = &item.cast<const features::ViewFeatures&>();
        into.keep_alive.append(item);
    } else if (py::isinstance<io::PointCloud>(item)) {
        view.cloud = item.cast<const io::PointCloud&>();
    } else if (IsPath(item)) {
        view.path = ToPath(item);
        view.source = view.path->string();
    } else if (py::isinstance<py::array>(item)) {
        view.cloud = CloudFromArrays(item, py::none(), "view");
    } else if (IsOpen3d(item)) {
        view.cloud = CloudFromOpen3d(item, "view");
    } else {
        throw py::type_error(
            "a view is an oe3d.Features, an oe3d.Cloud, an (N, 3) array, an "
            "open3d.geometry.PointCloud or a .pcd/.ply path; got " +
            TypeName(item));
    }
    return view;
}

PendingViews InspectViews(py::handle items) {
    PendingViews pending;
    const bool single = py::isinstance<features::ViewFeatures>(items) ||
                        py::isinstance<io::PointCloud>(items) || IsPath(items) ||
                        py::isinstance<py::array>(items) || IsOpen3d(items);
    if (single) {
        pending.views.push_back(InspectView(items, pending));
        return pending;
    }
    if (!py::isinstance<py::iterable>(items)) {
        throw py::type_error("expected a view or a sequence of views; got " + TypeName(items));
    }
    for (const py::handle item : items) pending.views.push_back(InspectView(item, pending));
    return pending;
}

features::ViewFeatures Realize(const PendingView& view, const features::FeatureParams& params) {
    if (view.ready) return *view.ready;
    if (view.cloud) return features::ExtractFeatures(*view.cloud, params);
    const io::PointCloud cloud = io::LoadCloud(*view.path);
    try {
        return features::ExtractFeatures(cloud, params);
    } catch (const InvalidInput& error) {
        throw InvalidInput(view.path->string() + ": " + error.what());
    }
}

std::vector<features::ViewFeatures> RealizeAll(const PendingViews& pending,
                                               const features::FeatureParams& params, int threads) {
    return RealizeAll(pending.views, params, threads);
}

std::vector<features::ViewFeatures> RealizeAll(const std::vector<PendingView>& pending,
                                               const features::FeatureParams& params, int threads) {
    params.Validate();
    const std::size_t n = pending.size();
    std::vector<features::ViewFeatures> views(n);
    // As the command line: one thread per view when there are several.
    features::FeatureParams one = params;
    one.threads = n > 1 ? 1 : params.threads;
    ParallelForDynamic(n, n > 1 ? threads : 1,
                       [&](std::size_t i) { views[i] = Realize(pending[i], one); });
    return views;
}

PendingPool InspectPool(py::handle pool) {
    PendingPool pending;
    if (pool.is_none()) return pending;
    if (IsPath(pool)) {
        pending.source = ToPath(pool);
    } else if (py::isinstance<py::array>(pool)) {
        const auto array = py::reinterpret_borrow<py::array>(pool);
        if (array.dtype().kind() != 'f') {
            throw py::type_error("pool: dtype " + DtypeText(array) +
                                 "; expected float32 or float64 spin images");
        }
        if (array.ndim() != 2) {
            throw InvalidInput("pool: shape " + ShapeText(array) +
                               "; expected (spin images, bins)");
        }
        const auto values = py::array_t<float, py::array::forcecast>(array).unchecked<2>();
        FeatureMatrix matrix(values.shape(0), values.shape(1));
        for (py::ssize_t r = 0; r < values.shape(0); ++r) {
            for (py::ssize_t c = 0; c < values.shape(1); ++c) matrix(r, c) = values(r, c);
        }
        pending.spin_images = std::move(matrix);
    } else {
        pending.views = InspectViews(pool);
    }
    return pending;
}

FeatureMatrix RealizePool(const PendingPool& pool, const features::FeatureParams& params,
                          int threads) {
    if (pool.spin_images) {
        if (pool.spin_images->rows() > 0 && pool.spin_images->cols() != params.Bins()) {
            throw InvalidInput("pool: spin images of " + std::to_string(pool.spin_images->cols()) +
                               " bins; the parameters make " + std::to_string(params.Bins()));
        }
        return *pool.spin_images;
    }
    std::vector<features::ViewFeatures> views;
    if (pool.source) {
        // As `oe3d init --pool`: a dataset folder, else a list file.
        const io::Dataset dataset = std::filesystem::is_directory(*pool.source)
                                        ? io::LoadDataset(*pool.source)
                                        : io::LoadViewList(*pool.source);
        std::vector<PendingView> files;  // no Python object: the GIL is released here
        for (const auto& view : dataset.views) {
            PendingView file;
            file.path = view.path;
            files.push_back(std::move(file));
        }
        views = RealizeAll(files, params, threads);
    } else {
        views = RealizeAll(pool.views, params, threads);
    }
    if (views.empty()) return FeatureMatrix(0, params.Bins());
    return representation::StackPool(views);
}

void BindClouds(py::module_& m) {
    py::class_<io::PointCloud>(m, "Cloud", R"doc(
A point cloud, as the library's readers make it (io::PointCloud).

Cloud(points, colours=None, *, sensor_origin=None)

points: an (N, 3) float32 or float64 array of x, y, z in metres; colours: None or an (N, 3)
uint8 array of R, G, B. As the PCD and PLY readers do, a point with a NaN or infinite
coordinate is dropped (with its colour), so a NaN-only array makes an empty cloud (which the
feature pipeline then rejects). A wrong dtype is a TypeError, a wrong shape an
oe3d.InvalidInput (a ValueError). sensor_origin: the viewpoint normals are turned toward
(default (0, 0, 0), as a file without VIEWPOINT).

The array attributes are read-only views of the cloud's memory (no copy).
)doc")
        .def(py::init([](py::handle points, py::handle colours, py::handle sensor_origin) {
                 io::PointCloud cloud = CloudFromArrays(points, colours, "Cloud");
                 if (!sensor_origin.is_none()) {
                     const auto origin = sensor_origin.cast<std::vector<float>>();
                     if (origin.size() != 3) {
                         throw InvalidInput("Cloud sensor_origin: expected 3 numbers");
                     }
                     cloud.sensor_origin = Eigen::Vector3f(origin[0], origin[1], origin[2]);
                 }
                 return cloud;
             }),
             "points"_a, "colours"_a = py::none(), py::kw_only(), "sensor_origin"_a = py::none())
        .def_static(
            "from_open3d", [](py::handle cloud) { return CloudFromOpen3d(cloud, "from_open3d"); },
            "cloud"_a,
            R"doc(A Cloud from an open3d.geometry.PointCloud: its points, and its colours (Open3D's
float RGB in [0, 1]) as uint8 when it has them. Non-finite points are dropped.)doc")
        .def_property_readonly(
            "points",
            [](py::object self) {
                const auto& cloud = self.cast<const io::PointCloud&>();
                return View<float>(self, cloud.points.empty() ? nullptr : cloud.points[0].data(),
                                   static_cast<py::ssize_t>(cloud.size()), 3);
            },
            "(N, 3) float32: the finite points, in metres (a read-only view).")
        .def_property_readonly(
            "colours",
            [](py::object self) -> py::object {
                const auto& cloud = self.cast<const io::PointCloud&>();
                if (!cloud.has_colour()) return py::none();
                return View<std::uint8_t>(self, cloud.colours[0].data(),
                                          static_cast<py::ssize_t>(cloud.colours.size()), 3);
            },
            "(N, 3) uint8 RGB per point, or None (a read-only view).")
        .def_property_readonly(
            "normals",
            [](py::object self) -> py::object {
                const auto& cloud = self.cast<const io::PointCloud&>();
                if (!cloud.has_normals()) return py::none();
                return View<float>(self, cloud.normals[0].data(),
                                   static_cast<py::ssize_t>(cloud.normals.size()), 3);
            },
            "(N, 3) float32 normals from the file's normal_x/y/z fields, or None.")
        .def_property_readonly(
            "labels",
            [](py::object self) -> py::object {
                const auto& cloud = self.cast<const io::PointCloud&>();
                if (!cloud.has_labels()) return py::none();
                return View<std::uint32_t>(self, cloud.labels.data(),
                                           static_cast<py::ssize_t>(cloud.labels.size()), -1);
            },
            "(N,) uint32: the file's label field, or None.")
        .def_property_readonly(
            "sensor_origin",
            [](const io::PointCloud& cloud) {
                return py::make_tuple(cloud.sensor_origin.x(), cloud.sensor_origin.y(),
                                      cloud.sensor_origin.z());
            },
            "The viewpoint (x, y, z) normals are turned toward (the file's VIEWPOINT).")
        .def_readonly("width", &io::PointCloud::width, "The file's WIDTH.")
        .def_readonly("height", &io::PointCloud::height,
                      "The file's HEIGHT (1 for an unorganized cloud).")
        .def(
            "save",
            [](const io::PointCloud& cloud, py::handle path, const std::string& encoding) {
                io::PcdEncoding kind = io::PcdEncoding::kBinary;
                if (encoding == "ascii") {
                    kind = io::PcdEncoding::kAscii;
                } else if (encoding == "binary_compressed") {
                    kind = io::PcdEncoding::kBinaryCompressed;
                } else if (encoding != "binary") {
                    throw InvalidArgument("save: encoding '" + encoding +
                                          "' is not ascii, binary or binary_compressed");
                }
                const std::filesystem::path file = ToPath(path);
                py::gil_scoped_release release;
                io::SavePcd(file, cloud, kind);
            },
            "path"_a, "encoding"_a = "binary",
            R"doc(Writes the cloud as a PCD file (io::SavePcd): encoding "ascii", "binary" or
"binary_compressed"; every encoding reads back exactly.)doc")
        .def("__len__", &io::PointCloud::size, "The number of points.")
        .def("__repr__", &CloudRepr);

    m.def(
        "load_cloud",
        [](py::handle path) {
            const std::filesystem::path file = ToPath(path);
            py::gil_scoped_release release;
            return io::LoadCloud(file);
        },
        "path"_a, R"doc(
Reads a .pcd or .ply file (by its extension, case-insensitive) as a Cloud.

Errors, with the reader's one-line message naming the file: oe3d.IoError (an OSError) when
the file is missing or unreadable, oe3d.FormatError (a ValueError) when its contents are not
what the format says, oe3d.InvalidInput (a ValueError) for another extension.
)doc");

    py::class_<features::ViewFeatures>(m, "Features", R"doc(
What the feature pipeline makes of one view (features::ViewFeatures), as read-only NumPy
views of the library's own arrays (no copy).

keypoints: (K, 3) float32 keypoint positions; spin_images: (K, bins) float32, row i the spin
image at keypoint i (bins = (image_width + 1) * (2 * image_width + 1)); colour: (72,) float32
HSV histogram or None when the view has no colour; esf: (640,) float32 ESF histogram or None
unless the esf parameter was on; radius: the size channel's radius in metres (the farthest
point from the centroid).
)doc")
        .def_property_readonly(
            "keypoints",
            [](py::object self) {
                return FeatureMatrixView(self,
                                         self.cast<const features::ViewFeatures&>().keypoints);
            },
            "(K, 3) float32 keypoint positions (a read-only view).")
        .def_property_readonly(
            "spin_images",
            [](py::object self) {
                return FeatureMatrixView(self,
                                         self.cast<const features::ViewFeatures&>().spin_images);
            },
            "(K, bins) float32 spin images, one row per keypoint (a read-only view).")
        .def_property_readonly(
            "colour",
            [](py::object self) {
                return VectorView(self, self.cast<const features::ViewFeatures&>().colour);
            },
            "(72,) float32 HSV histogram summing to 1, or None (a read-only view).")
        .def_property_readonly(
            "esf",
            [](py::object self) {
                return VectorView(self, self.cast<const features::ViewFeatures&>().esf);
            },
            "(640,) float32 ESF histogram summing to 1, or None unless esf was on.")
        .def_readonly("radius", &features::ViewFeatures::radius,
                      "The farthest point's distance from the view's centroid, metres (the size "
                      "channel, size_weight); 0 for features stored before it was measured.")
        .def(
            "__len__", [](const features::ViewFeatures& view) { return view.spin_images.rows(); },
            "The number of keypoints.")
        .def("__repr__", [](const features::ViewFeatures& view) {
            return "oe3d.Features(" + std::to_string(view.spin_images.rows()) + " keypoints, " +
                   std::to_string(view.spin_images.cols()) + " bins" +
                   (view.colour.size() > 0 ? ", colour" : "") +
                   (view.esf.size() > 0 ? ", esf" : "") + ")";
        });

    const auto feature_names = FeatureFieldNames();
    const std::string extract_doc = R"doc(
extract_features(view, **params) -> Features

Runs the feature pipeline (features::ExtractFeatures) on one view: an oe3d.Cloud, an (N, 3)
xyz array, an open3d.geometry.PointCloud or a .pcd/.ply path. The GIL is released while it
runs. Keyword parameters (the library's names and defaults; others are a TypeError):

)doc" + ParamsDoc(feature_names) + R"doc(
A bad value is oe3d.InvalidArgument, a cloud with fewer than min_points finite points
oe3d.InvalidInput (both ValueErrors).
)doc";
    m.def(
        "extract_features",
        [](py::handle view, py::kwargs kwargs) {
            const auto params = ApplyFeatureParams(kwargs, "extract_features");
            PendingViews pending;
            const PendingView one = InspectView(view, pending);
            py::gil_scoped_release release;
            return Realize(one, params);
        },
        "view"_a, extract_doc.c_str());
}

}  // namespace oe3d::python
