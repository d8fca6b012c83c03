# As oe3d_add_tests(topics), plus: the sampler kernel test reads the module's private header,
# compiled as the library is (no a*b+c fusion); GCC 12 reports _mm512_undefined_ps() inside
# Eigen's AVX-512 packets as "maybe uninitialized", a false positive.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT sources)
  return()
endif()
add_executable(oe3d_topics_tests ${sources})
target_link_libraries(oe3d_topics_tests PRIVATE oe3d::topics oe3d_test_support
  GTest::gtest GTest::gtest_main)
target_include_directories(oe3d_topics_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/topics)
oe3d_set_warnings(oe3d_topics_tests)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(oe3d_topics_tests PRIVATE -ffp-contract=off -Wno-maybe-uninitialized)
endif()
gtest_discover_tests(oe3d_topics_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
