// What the pieces of the Python module oe3d._oe3d share (docs/python.md). The module adds no
// logic of its own: it converts Python values to the library's types and back, releases the
// GIL around every call that computes or touches a file, and turns the library's exceptions
// into Python ones.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "oe3d/core/types.h"
#include "oe3d/features/features.h"
#include "oe3d/io/point_cloud.h"
#include "oe3d/learning/agent.h"

namespace oe3d::python {

namespace py = pybind11;

void BindErrors(py::module_& m);
void BindClouds(py::module_& m);
void BindCamera(py::module_& m);
void BindAgent(py::module_& m);
void BindMemory(py::module_& m);
void BindEvaluate(py::module_& m);

// ---- parameters (params.cpp) ----

// The text form AgentParams::Set reads, of a Python value: bool (and numpy.bool_) as
// true/false, int and float (and numpy scalars) as their shortest exact text, str as it is.
// TypeError naming `name` for anything else.
std::string ValueText(std::string_view name, py::handle value);

// The names of AgentParams::Fields(), in order.
std::vector<std::string> AgentFieldNames();
// The feature pipeline's fields (features::FeatureParams::Fields()) and `threads`.
std::vector<std::string> FeatureFieldNames();
// FeatureParams with every keyword of `kwargs` set (FeatureParams::Set; threads as a number).
// A keyword not among FeatureFieldNames() is a TypeError naming `function`.
features::FeatureParams ApplyFeatureParams(const py::kwargs& kwargs, std::string_view function);

// `base` with every keyword of `kwargs` set (AgentParams::Set, in Fields() order, as the
// command line applies them). A keyword not in `allowed` is a TypeError naming `function` and
// listing the allowed names; a bad value is InvalidArgument (the library's message). `renamed`
// maps a Python keyword to the field it sets (evaluate's method_seed -> seed).
learning::AgentParams ApplyParams(
    learning::AgentParams base, const py::kwargs& kwargs, const std::vector<std::string>& allowed,
    std::string_view function,
    const std::vector<std::pair<std::string, std::string>>& renamed = {});

// (name, text) pairs as a dict.
py::dict FieldsDict(const std::vector<std::pair<std::string, std::string>>& fields);

// "    name = default\n" for each of `names`, in that order, the defaults those of
// AgentParams::Fields() and FeatureParams::Fields() (for docstrings).
std::string ParamsDoc(const std::vector<std::string>& names);

// Seconds (a Python number) as the library's timeout; InvalidArgument outside 0..86400 s.
std::chrono::milliseconds Timeout(double seconds);

// A JSON value (from the evaluation's result writer) as the Python object json.loads makes
// of its text: dict, list, str, int, float, bool, None.
py::object JsonToPython(const nlohmann::json& value);

// ---- views (views.cpp) ----

// True for str and os.PathLike.
bool IsPath(py::handle value);
std::filesystem::path ToPath(py::handle value);

// A cloud from arrays, with the file readers' rules (io/pcd.h): points with a non-finite
// coordinate (after conversion to float) are dropped with their colour. points: (N, 3)
// float32 or float64; colours: None or (N, 3) uint8. Wrong dtype: TypeError; wrong shape or
// length: InvalidInput naming `what`.
io::PointCloud CloudFromArrays(py::handle points, py::handle colours, std::string_view what);
// An open3d.geometry.PointCloud's points and (when it has them) colours, colours in [0, 1]
// scaled to 0..255 as Open3D's own readers scale them.
io::PointCloud CloudFromOpen3d(py::handle cloud, std::string_view what);

// One view given from Python, inspected with the GIL held and realized (loaded, described)
// without it. Exactly one of `ready`, `cloud`, `path` is set. `ready` borrows a Features
// object that PendingViews::keep_alive holds.
struct PendingView {
    const features::ViewFeatures* ready = nullptr;
    std::optional<io::PointCloud> cloud;
    std::optional<std::filesystem::path> path;
    std::string source;  // the path as given, for the memory's records; else empty
};

struct PendingViews {
    std::vector<PendingView> views;
    py::list keep_alive;  // the Python objects the views borrow from
};

// A view is a Features, a Cloud, an (N, 3) xyz array, an open3d.geometry.PointCloud or a
// path (str or os.PathLike) of a .pcd/.ply file. TypeError for anything else.
PendingView InspectView(py::handle item, PendingViews& into);
// One view or a sequence (any iterable) of views.
PendingViews InspectViews(py::handle items);

// Without the GIL: the view's features with `params` (loading the file first for a path;
// InvalidInput then names the file, as the command line does).
features::ViewFeatures Realize(const PendingView& view, const features::FeatureParams& params);
// Every view's features, in parallel over views on `threads` threads (0 = every core).
std::vector<features::ViewFeatures> RealizeAll(const PendingViews& views,
                                               const features::FeatureParams& params, int threads);
std::vector<features::ViewFeatures> RealizeAll(const std::vector<PendingView>& views,
                                               const features::FeatureParams& params, int threads);

// The spin images of the views a shared dictionary is learned from (without the GIL once
// inspected): a dataset folder or list file (as `oe3d init --pool`), a sequence of views, an
// (M, bins) float32/float64 array of spin images, or None (empty).
struct PendingPool {
    std::optional<std::filesystem::path> source;  // folder or list file
    std::optional<FeatureMatrix> spin_images;     // an array given as such
    PendingViews views;
};
PendingPool InspectPool(py::handle pool);
FeatureMatrix RealizePool(const PendingPool& pool, const features::FeatureParams& params,
                          int threads);

}  // namespace oe3d::python
