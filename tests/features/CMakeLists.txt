# The features tests: one GoogleTest program of *_test.cpp (no PCL), and, with
# OE3D_WITH_PCL_TESTS, the PCL oracle in pcl/ (PCL is a test-only dependency, never linked into
# the library or the program).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(oe3d_features_tests ${sources})
target_link_libraries(oe3d_features_tests PRIVATE oe3d::features oe3d_test_support
  GTest::gtest GTest::gtest_main)
# Round like the library (built with -ffp-contract=off) in the brute-force oracles.
target_compile_options(oe3d_features_tests PRIVATE -ffp-contract=off)
oe3d_set_warnings(oe3d_features_tests)
gtest_discover_tests(oe3d_features_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

if(OE3D_WITH_PCL_TESTS)
  include(${CMAKE_CURRENT_SOURCE_DIR}/pcl/pcl_reference.cmake)
  add_executable(oe3d_features_pcl_tests ${CMAKE_CURRENT_SOURCE_DIR}/pcl/pcl_oracle_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/pcl/pcl_esf_test.cpp)
  target_link_libraries(oe3d_features_pcl_tests PRIVATE oe3d::features oe3d_test_support
    oe3d_features_pcl_reference GTest::gtest GTest::gtest_main)
  target_compile_options(oe3d_features_pcl_tests PRIVATE -ffp-contract=off)
  oe3d_set_warnings(oe3d_features_pcl_tests)
  gtest_discover_tests(oe3d_features_pcl_tests DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
