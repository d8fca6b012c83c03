oe3d_add_module(topics DEPS dictionary)
if(TARGET oe3d_topics AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  get_target_property(type oe3d_topics TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    # The sampler's SIMD and scalar paths must round identically: never fuse a*b+c.
    # GCC 12 reports _mm512_undefined_ps() in Eigen's AVX-512 packets as "maybe uninitialized".
    target_compile_options(oe3d_topics PRIVATE -ffp-contract=off -Wno-maybe-uninitialized)
  endif()
endif()
