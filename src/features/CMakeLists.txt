oe3d_add_module(features DEPS io core)
# Spin-image bins are matched against PCL to 1e-6: keep the compiler from fusing multiplies and
# adds (-march=native has FMA) so that every product is rounded as in PCL's own build.
target_compile_options(oe3d_features PRIVATE -ffp-contract=off)
# The spin-image loop vectorises only without errno from sqrt and with FP operations free to run
# speculatively (both change no value: IEEE results are the same, exceptions are never read).
set_source_files_properties(spin_image.cpp PROPERTIES COMPILE_OPTIONS
  "-fno-math-errno;-fno-trapping-math")
