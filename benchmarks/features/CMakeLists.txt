# oe3d_features_benchmark: our pipeline alone (no PCL). With OE3D_WITH_PCL_TESTS,
# oe3d_features_pcl_benchmark runs PCL 1.13's pipeline beside ours in one process.
add_executable(oe3d_features_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/features_benchmark.cpp)
target_link_libraries(oe3d_features_benchmark PRIVATE oe3d::features oe3d_test_support
  benchmark::benchmark)
oe3d_set_warnings(oe3d_features_benchmark)

if(OE3D_WITH_PCL_TESTS)
  # Debian's PCL io pulls in VTK, whose targets link MPI::MPI_C: find MPI (a C package) first.
  enable_language(C)
  find_package(MPI COMPONENTS C)
  find_package(PCL 1.13 REQUIRED COMPONENTS common io features filters kdtree search)
  add_executable(oe3d_features_pcl_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/pcl/features_pcl_benchmark.cpp)
  target_include_directories(oe3d_features_pcl_benchmark SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(oe3d_features_pcl_benchmark PRIVATE oe3d::features oe3d_test_support
    benchmark::benchmark ${PCL_LIBRARIES})
  oe3d_set_warnings(oe3d_features_pcl_benchmark)
endif()
