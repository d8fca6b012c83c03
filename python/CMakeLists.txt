# The Python module oe3d (docs/python.md): the C++ extension oe3d._oe3d (pybind11, Debian's
# pybind11-dev) over the library, and the pure-Python package files beside it in python/oe3d/.
#
# In the normal build the package is assembled in <build>/python/oe3d (the extension plus a
# copy of python/oe3d/*.py), so that PYTHONPATH=<build>/python imports it; tests/python runs
# pytest on it. `pip install ./python` (python/setup.py) builds the target oe3d_python with
# OE3D_PYTHON_OUTPUT_DIR set to where setuptools packages the extension.

# Debian's interpreter, where apt installs python3-numpy (and pytest, open3d), unless the caller
# names one (pip passes the interpreter it runs under, e.g. a virtual environment's).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
# For tests/python (another folder's scope).
set(OE3D_PYTHON_EXECUTABLE "${Python3_EXECUTABLE}" CACHE INTERNAL "The module's interpreter")
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "OE3D_BUILD_PYTHON needs pybind11 (Debian pybind11-dev, python3-dev: "
                      "scripts/setup installs them); or configure with -DOE3D_BUILD_PYTHON=OFF")
endif()

set(OE3D_PYTHON_OUTPUT_DIR "${PROJECT_BINARY_DIR}/python/oe3d"
    CACHE PATH "Where the extension module _oe3d is written")

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(oe3d_python MODULE ${sources})
target_link_libraries(oe3d_python PRIVATE oe3d::oe3d)
oe3d_set_warnings(oe3d_python)
target_compile_definitions(oe3d_python PRIVATE OE3D_VERSION="${PROJECT_VERSION}")
set_target_properties(oe3d_python PROPERTIES
  OUTPUT_NAME _oe3d
  LIBRARY_OUTPUT_DIRECTORY "${OE3D_PYTHON_OUTPUT_DIR}")

# The package's Python files beside the extension (build tree only; pip packages its own).
if(OE3D_PYTHON_OUTPUT_DIR STREQUAL "${PROJECT_BINARY_DIR}/python/oe3d")
  file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/oe3d/*.py)
  add_custom_target(oe3d_python_files ALL
    COMMAND ${CMAKE_COMMAND} -E make_directory "${OE3D_PYTHON_OUTPUT_DIR}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${package_files} "${OE3D_PYTHON_OUTPUT_DIR}"
    COMMENT "Copying the oe3d package's Python files to ${OE3D_PYTHON_OUTPUT_DIR}")
  add_dependencies(oe3d_python oe3d_python_files)
endif()

# The C++ side of benchmarks/python/overhead.py (the library's own cost of the same calls).
if(OE3D_BUILD_BENCHMARKS)
  add_executable(oe3d_python_overhead_reference
    ${PROJECT_SOURCE_DIR}/benchmarks/python/overhead_reference.cpp)
  target_link_libraries(oe3d_python_overhead_reference PRIVATE oe3d::oe3d)
  oe3d_set_warnings(oe3d_python_overhead_reference)
  set_target_properties(oe3d_python_overhead_reference PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
endif()
