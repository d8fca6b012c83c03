oe3d_add_tests(scene)

# oe3d_scene_pcl_tests: PCL's SACSegmentation and EuclideanClusterExtraction as oracles, and its
# supervoxels + LCCP as the convex segmenter's peer.
# Test-only; PCL is never linked into the library or the program.
if(OE3D_WITH_PCL_TESTS)
  find_package(PCL 1.13 REQUIRED COMPONENTS common io sample_consensus segmentation search kdtree octree)
  file(GLOB scene_pcl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pcl/*_test.cpp)
  add_executable(oe3d_scene_pcl_tests ${scene_pcl_sources})
  target_link_libraries(oe3d_scene_pcl_tests PRIVATE oe3d::scene oe3d_test_support
    GTest::gtest GTest::gtest_main ${PCL_LIBRARIES})
  target_include_directories(oe3d_scene_pcl_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(oe3d_scene_pcl_tests PRIVATE ${PCL_DEFINITIONS})
  # Debian builds PCL for baseline x86-64: its headers under -march=native change Eigen's
  # alignment and crash inside PCL.
  target_compile_options(oe3d_scene_pcl_tests PRIVATE -march=x86-64 -mtune=generic)
  gtest_discover_tests(oe3d_scene_pcl_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
