oe3d_add_module(learning DEPS representation)
# GCC 12 reports _mm512_undefined_ps() inside Eigen's AVX-512 packets (-march=native) as
# "maybe uninitialized": a false positive in the compiler's own intrinsics header.
if(TARGET oe3d_learning AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  get_target_property(type oe3d_learning TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    target_compile_options(oe3d_learning PRIVATE -Wno-maybe-uninitialized)
  endif()
endif()
