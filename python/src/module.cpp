// The extension module oe3d._oe3d; the package oe3d (python/oe3d/__init__.py) re-exports it.
#include "bindings.h"

PYBIND11_MODULE(_oe3d, m) {
    m.doc() =
        "oe3d's C++ library (open-ended 3D object category learning) for Python; "
        "see docs/python.md.";
    m.attr("__version__") = OE3D_VERSION;
    oe3d::python::BindErrors(m);
    oe3d::python::BindClouds(m);
    oe3d::python::BindCamera(m);
    oe3d::python::BindAgent(m);
    oe3d::python::BindMemory(m);
    oe3d::python::BindEvaluate(m);
}
