# oe3d_features_benchmark: our pipeline alone (no PCL). With OE3D_WITH_PCL_TESTS,
# oe3d_features_pcl_benchmark runs PCL 1.13's pipeline beside ours in one process.
# oe3d_esf_benchmark / oe3d_esf_pcl_benchmark: the same for ESF (esf.h); oe3d_esf_pcl_accuracy
# puts our ESF and PCL's through one classifier (an experiment, docs/results.md section 8).
add_executable(oe3d_features_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/features_benchmark.cpp)
target_link_libraries(oe3d_features_benchmark PRIVATE oe3d::features oe3d_test_support
  benchmark::benchmark)
oe3d_set_warnings(oe3d_features_benchmark)
add_executable(oe3d_esf_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/esf_benchmark.cpp)
target_link_libraries(oe3d_esf_benchmark PRIVATE oe3d::features oe3d_test_support
  benchmark::benchmark)
oe3d_set_warnings(oe3d_esf_benchmark)

if(OE3D_WITH_PCL_TESTS)
  include(${PROJECT_SOURCE_DIR}/tests/features/pcl/pcl_reference.cmake)
  add_executable(oe3d_features_pcl_benchmark
    ${CMAKE_CURRENT_SOURCE_DIR}/pcl/features_pcl_benchmark.cpp)
  target_link_libraries(oe3d_features_pcl_benchmark PRIVATE oe3d::features oe3d_test_support
    oe3d_features_pcl_reference benchmark::benchmark)
  oe3d_set_warnings(oe3d_features_pcl_benchmark)
  add_executable(oe3d_esf_pcl_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/pcl/esf_pcl_benchmark.cpp)
  target_link_libraries(oe3d_esf_pcl_benchmark PRIVATE oe3d::features oe3d_test_support
    oe3d_features_pcl_reference benchmark::benchmark)
  oe3d_set_warnings(oe3d_esf_pcl_benchmark)
  # An experiment (docs/results.md section 8): our ESF and PCL's through one classifier.
  add_executable(oe3d_esf_pcl_accuracy ${CMAKE_CURRENT_SOURCE_DIR}/pcl/esf_pcl_accuracy.cpp)
  target_link_libraries(oe3d_esf_pcl_accuracy PRIVATE oe3d::features oe3d::evaluation
    oe3d::representation oe3d_features_pcl_reference)
  oe3d_set_warnings(oe3d_esf_pcl_accuracy)
endif()
