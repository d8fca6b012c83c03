# The io tests: one GoogleTest program over tests/io/*_test.cpp, plus, with OE3D_WITH_PCL_TESTS,
# a separate program that checks LoadPcd against pcl::io::loadPCDFile on the real fixtures.
find_package(liblzf REQUIRED)
find_package(PNG REQUIRED)  # tests/support/png_writer.h writes masks and bad depth crops
find_package(JPEG REQUIRED)  # tests/support/jpeg_writer.h writes mesh textures
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)  # furniture_catalog_test.cpp writes zips

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(oe3d_io_tests ${sources})
# oe3d::features only for wrgbd_crop_features_test.cpp (a crop view and its PCD give the same
# spin images).
target_link_libraries(oe3d_io_tests PRIVATE oe3d::io oe3d::features oe3d_test_support
  GTest::gtest GTest::gtest_main liblzf::liblzf PNG::PNG JPEG::JPEG PkgConfig::LIBZIP)
# Crash inputs found by the fuzzers (fuzz/), replayed by regressions_test.cpp.
target_compile_definitions(oe3d_io_tests PRIVATE
  OE3D_IO_REGRESSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/regressions"
  OE3D_IO_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../fuzz/corpus"
  OE3D_CATALOGUE_TABLE="${PROJECT_SOURCE_DIR}/catalogue/sweethome3d-furniture.tsv")
# The crop fuzzer's input layout (fuzz/wrgbd_crop_input.h), for replaying its regressions.
target_include_directories(oe3d_io_tests PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
oe3d_set_warnings(oe3d_io_tests)
gtest_discover_tests(oe3d_io_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

if(OE3D_WITH_PCL_TESTS)
  find_package(PCL 1.13 REQUIRED COMPONENTS common io)
  add_executable(oe3d_io_pcl_tests ${CMAKE_CURRENT_SOURCE_DIR}/pcl/pcd_pcl_test.cpp)
  target_include_directories(oe3d_io_pcl_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(oe3d_io_pcl_tests PRIVATE ${PCL_DEFINITIONS})
  # Debian builds PCL for baseline x86-64: its headers under -march=native change Eigen's
  # alignment and crash inside PCL.
  target_compile_options(oe3d_io_pcl_tests PRIVATE -march=x86-64 -mtune=generic)
  target_link_libraries(oe3d_io_pcl_tests PRIVATE oe3d::io oe3d_test_support GTest::gtest
    GTest::gtest_main ${PCL_LIBRARIES})
  oe3d_set_warnings(oe3d_io_pcl_tests)
  gtest_discover_tests(oe3d_io_pcl_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
