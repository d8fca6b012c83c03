# The ROS 1 node oe3d_ros (docs/ros.md), built when Debian's ROS 1 is found (scripts/setup
# installs it); the library never depends on ROS.
#
# Debian's ROS 1 headers (roscpp 1.15, the prebuilt messages, ros/serialization.h) do not
# compile as C++20, so the node's ROS translation units are C++17 and reach the library through
# oe3d_ros_bridge: a C++20 static library whose headers (settings.h, cloud_message.h,
# pipeline.h) are C++17 and include nothing of the library.
#
# The node's own messages and services (msg/, srv/, package oe3d_ros) are generated here with
# Debian's gencpp (C++ headers) and genpy (Python classes, for rospy, rostopic and rosservice:
# PYTHONPATH=<build>/ros/python), called directly with Debian's /usr/bin/python3 (where apt
# installs genmsg), not through catkin.

find_package(PkgConfig REQUIRED)
pkg_check_modules(ROSCPP QUIET IMPORTED_TARGET roscpp)
find_program(OE3D_ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_file(OE3D_GENCPP gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
find_path(OE3D_GENCPP_TEMPLATES msg.h.template PATHS /usr/share/gencpp NO_DEFAULT_PATH)
find_file(OE3D_GENMSG_PY genmsg_py.py PATHS /usr/lib/genpy NO_DEFAULT_PATH)
find_file(OE3D_GENSRV_PY gensrv_py.py PATHS /usr/lib/genpy NO_DEFAULT_PATH)
find_path(OE3D_ROS_MSG_ROOT std_msgs/msg/Header.msg PATHS /usr/share NO_DEFAULT_PATH)
find_path(OE3D_ROS_MSG_HEADERS visualization_msgs/MarkerArray.h)

set(missing "")
foreach(item ROSCPP_FOUND OE3D_ROS_PYTHON OE3D_GENCPP OE3D_GENCPP_TEMPLATES OE3D_GENMSG_PY
             OE3D_GENSRV_PY OE3D_ROS_MSG_ROOT OE3D_ROS_MSG_HEADERS)
  if(NOT ${item})
    list(APPEND missing ${item})
  endif()
endforeach()
foreach(package geometry_msgs sensor_msgs)
  if(OE3D_ROS_MSG_ROOT AND NOT EXISTS ${OE3D_ROS_MSG_ROOT}/${package}/msg)
    list(APPEND missing ${package}/msg)
  endif()
endforeach()
if(missing)
  message(STATUS "oe3d_ros: not built, ROS 1 not found (missing: ${missing}); "
                 "scripts/setup --ros installs it (docs/ros.md)")
  set(OE3D_ROS_BUILT OFF CACHE INTERNAL "The ROS node is built")
  return()
endif()
set(OE3D_ROS_BUILT ON CACHE INTERNAL "The ROS node is built")
message(STATUS "oe3d_ros: building the ROS node (roscpp ${ROSCPP_VERSION})")

# Messages and services.
file(GLOB messages CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg)
file(GLOB services CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/srv/*.srv)
set(include_flags
  -Ioe3d_ros:${CMAKE_CURRENT_SOURCE_DIR}/msg
  -Istd_msgs:${OE3D_ROS_MSG_ROOT}/std_msgs/msg
  -Igeometry_msgs:${OE3D_ROS_MSG_ROOT}/geometry_msgs/msg
  -Isensor_msgs:${OE3D_ROS_MSG_ROOT}/sensor_msgs/msg)
set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/include/oe3d_ros)
set(py_dir ${CMAKE_CURRENT_BINARY_DIR}/python/oe3d_ros)
set(generated_cpp "")
set(generated_py "")
foreach(kind msg srv)
  if(kind STREQUAL msg)
    set(sources ${messages})
    set(py_generator ${OE3D_GENMSG_PY})
  else()
    set(sources ${services})
    set(py_generator ${OE3D_GENSRV_PY})
  endif()
  set(py_files "")
  foreach(source IN LISTS sources)
    get_filename_component(name ${source} NAME_WE)
    set(outputs ${cpp_dir}/${name}.h)
    if(kind STREQUAL srv)
      list(APPEND outputs ${cpp_dir}/${name}Request.h ${cpp_dir}/${name}Response.h)
    endif()
    add_custom_command(OUTPUT ${outputs}
      COMMAND ${OE3D_ROS_PYTHON} ${OE3D_GENCPP} ${source} ${include_flags} -p oe3d_ros
              -o ${cpp_dir} -e ${OE3D_GENCPP_TEMPLATES}
      DEPENDS ${source} ${messages}
      COMMENT "gencpp oe3d_ros/${name}" VERBATIM)
    list(APPEND generated_cpp ${outputs})
    add_custom_command(OUTPUT ${py_dir}/${kind}/_${name}.py
      COMMAND ${OE3D_ROS_PYTHON} ${py_generator} ${source} ${include_flags} -p oe3d_ros
              -o ${py_dir}/${kind}
      DEPENDS ${source} ${messages}
      COMMENT "genpy oe3d_ros/${name}" VERBATIM)
    list(APPEND py_files ${py_dir}/${kind}/_${name}.py)
  endforeach()
  add_custom_command(OUTPUT ${py_dir}/${kind}/__init__.py
    COMMAND ${OE3D_ROS_PYTHON} ${OE3D_GENMSG_PY} -o ${py_dir}/${kind} --initpy
    DEPENDS ${py_files} COMMENT "genpy oe3d_ros.${kind}" VERBATIM)
  list(APPEND generated_py ${py_files} ${py_dir}/${kind}/__init__.py)
endforeach()
file(MAKE_DIRECTORY ${py_dir})
file(WRITE ${py_dir}/__init__.py "")
add_custom_target(oe3d_ros_messages ALL DEPENDS ${generated_cpp} ${generated_py})

# The library side (C++20).
pkg_check_modules(CAIRO_ROS REQUIRED IMPORTED_TARGET cairo)
add_library(oe3d_ros_bridge STATIC
  src/settings.cpp src/cloud_decoding.cpp src/pipeline.cpp src/marker_drawing.cpp)
target_include_directories(oe3d_ros_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(oe3d_ros_bridge PRIVATE oe3d::scene oe3d::memory oe3d::io
  PkgConfig::CAIRO_ROS)
oe3d_set_warnings(oe3d_ros_bridge)

# The ROS side (C++17): the node and its tools.
function(oe3d_ros_program target source)
  add_executable(${target} ${source})
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_include_directories(${target} SYSTEM PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include)
  target_compile_definitions(${target} PRIVATE ROS_PACKAGE_NAME="oe3d_ros")
  target_link_libraries(${target} PRIVATE oe3d_ros_bridge PkgConfig::ROSCPP)
  add_dependencies(${target} oe3d_ros_messages)
  oe3d_set_warnings(${target})
endfunction()
oe3d_ros_program(oe3d_ros src/node.cpp)
oe3d_ros_program(oe3d_ros_cloud src/cloud_tool.cpp)
oe3d_ros_program(oe3d_ros_latency src/latency.cpp)
oe3d_ros_program(oe3d_ros_draw src/draw_tool.cpp)
install(TARGETS oe3d_ros RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
