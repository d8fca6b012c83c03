oe3d_add_module(core LIBS Eigen3::Eigen Threads::Threads)
if(OE3D_NATIVE)
  # Eigen's alignment, and so the layout of every Eigen object that crosses the library's
  # boundary, follows the SIMD flags: a project using an installed -march=native build must
  # compile the same way (freeing a 64-byte-aligned AVX-512 allocation with 16-byte-aligned
  # code corrupts the heap).
  target_compile_options(oe3d_core INTERFACE $<INSTALL_INTERFACE:-march=native>)
endif()
