cmake_minimum_required(VERSION 3.25)
project(oe3d VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Open-ended 3D object category learning and recognition")

option(OE3D_BUILD_TESTS "Build the GoogleTest suites" ON)
option(OE3D_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(OE3D_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(OE3D_WITH_PCL_TESTS "Build the tests and benchmarks that use PCL as an oracle" OFF)
option(OE3D_WERROR "Treat warnings as errors" ON)
option(OE3D_NATIVE "Optimise for this machine's processor (-march=native)" OFF)
option(OE3D_BUILD_PYTHON "Build the Python module oe3d (pybind11; python/, docs/python.md)" ON)
option(OE3D_BUILD_ROS "Build the ROS 1 node oe3d_ros when ROS is found (ros/, docs/ros.md)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(OE3D_NATIVE)
  add_compile_options(-march=native)
endif()

include(GNUInstallDirs)
include(cmake/oe3d_module.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

if(OE3D_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(OE3D_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
if(OE3D_WITH_PCL_TESTS)
  # PCL is the test oracle only (never linked into the library or the program). It is found
  # once here: finding it (and VTK behind it) again in sibling folders redefines VTK's
  # imported targets and fails.
  # VTK (behind PCL's io) finds MPI for C, which needs the C language enabled.
  enable_language(C)
  find_package(PCL 1.13 REQUIRED
    COMPONENTS common io features filters kdtree search sample_consensus segmentation)
endif()

# Modules follow the data; each depends only on modules listed before it.
set(OE3D_MODULES core io camera features dictionary topics representation learning memory
  evaluation scene server)
foreach(module IN LISTS OE3D_MODULES)
  add_subdirectory(src/${module})
endforeach()

# The umbrella target other projects link: oe3d::oe3d.
add_library(oe3d INTERFACE)
add_library(oe3d::oe3d ALIAS oe3d)
foreach(module IN LISTS OE3D_MODULES)
  target_link_libraries(oe3d INTERFACE oe3d_${module})
endforeach()

add_subdirectory(apps/oe3d)
if(OE3D_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(OE3D_BUILD_ROS)
  add_subdirectory(ros)
endif()

if(OE3D_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(OE3D_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
if(OE3D_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Install and export, so that another project can find_package(oe3d).
include(CMakePackageConfigHelpers)
install(DIRECTORY include/oe3d DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS oe3d EXPORT oe3dTargets)
install(EXPORT oe3dTargets NAMESPACE oe3d:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/oe3d)
configure_package_config_file(cmake/oe3dConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/oe3dConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/oe3d)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/oe3dConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/oe3dConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/oe3dConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/oe3d)
