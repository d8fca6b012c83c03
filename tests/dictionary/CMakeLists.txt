# As oe3d_add_tests(dictionary), plus: GCC 12 reports _mm512_undefined_ps() inside Eigen's
# AVX-512 packets (-march=native) as "maybe uninitialized", a false positive.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT sources)
  return()
endif()
add_executable(oe3d_dictionary_tests ${sources})
target_link_libraries(oe3d_dictionary_tests PRIVATE oe3d::dictionary oe3d_test_support
  GTest::gtest GTest::gtest_main)
oe3d_set_warnings(oe3d_dictionary_tests)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(oe3d_dictionary_tests PRIVATE -Wno-maybe-uninitialized)
endif()
gtest_discover_tests(oe3d_dictionary_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
