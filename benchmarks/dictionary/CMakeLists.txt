# As oe3d_add_benchmarks(dictionary), plus: GCC 12 reports _mm512_undefined_ps() inside Eigen's
# AVX-512 packets (-march=native) as "maybe uninitialized", a false positive.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
foreach(source IN LISTS sources)
  get_filename_component(stem ${source} NAME_WE)
  add_executable(oe3d_${stem} ${source})
  target_link_libraries(oe3d_${stem} PRIVATE oe3d::dictionary oe3d_test_support benchmark::benchmark)
  oe3d_set_warnings(oe3d_${stem})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(oe3d_${stem} PRIVATE -Wno-maybe-uninitialized)
  endif()
endforeach()
