# oe3d_depth_camera_benchmark: views of a 5,120-triangle geodesic sphere (tests/camera/
# test_meshes.h).
add_executable(oe3d_depth_camera_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/depth_camera_benchmark.cpp)
target_include_directories(oe3d_depth_camera_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests/camera)
target_link_libraries(oe3d_depth_camera_benchmark PRIVATE oe3d::camera benchmark::benchmark)
oe3d_set_warnings(oe3d_depth_camera_benchmark)
