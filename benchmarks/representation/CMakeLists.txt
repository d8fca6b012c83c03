# The recognition benchmark needs the whole pipeline (io, features, learning), not only
# oe3d::representation, so it is declared here rather than by oe3d_add_benchmarks.
add_executable(oe3d_recognition_benchmark recognition_benchmark.cpp)
target_link_libraries(oe3d_recognition_benchmark PRIVATE oe3d::learning oe3d::io oe3d::features
  oe3d_test_support benchmark::benchmark)
oe3d_set_warnings(oe3d_recognition_benchmark)
