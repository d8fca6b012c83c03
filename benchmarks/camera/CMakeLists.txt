# oe3d_depth_camera_benchmark: views of a 5,120-triangle geodesic sphere (tests/camera/
# test_meshes.h). Until src/io/mesh.cpp exists, tests/camera/support/mesh_stand_in.cpp defines
# the mesh functions of io/mesh.h the renderer calls.
set(sources ${CMAKE_CURRENT_SOURCE_DIR}/depth_camera_benchmark.cpp)
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/src/io/mesh.cpp)
  list(APPEND sources ${PROJECT_SOURCE_DIR}/tests/camera/support/mesh_stand_in.cpp)
endif()
add_executable(oe3d_depth_camera_benchmark ${sources})
target_include_directories(oe3d_depth_camera_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests/camera)
target_link_libraries(oe3d_depth_camera_benchmark PRIVATE oe3d::camera benchmark::benchmark)
oe3d_set_warnings(oe3d_depth_camera_benchmark)
