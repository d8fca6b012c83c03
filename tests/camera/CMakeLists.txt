# The camera tests: one GoogleTest program of *_test.cpp. oe3d::features for the check that the
# feature pipeline reads a rendered view; src/camera for the rasteriser's private header
# (zbuffer_test.cpp).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(oe3d_camera_tests ${sources})
target_link_libraries(oe3d_camera_tests PRIVATE oe3d::camera oe3d::features oe3d_test_support
  GTest::gtest GTest::gtest_main)
target_include_directories(oe3d_camera_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/camera)
oe3d_set_warnings(oe3d_camera_tests)
gtest_discover_tests(oe3d_camera_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
