oe3d_add_module(features DEPS io core)
# Spin-image bins are matched against PCL to 1e-6: keep the compiler from fusing multiplies and
# adds (-march=native has FMA) so that every product is rounded as in PCL's own build.
target_compile_options(oe3d_features PRIVATE -ffp-contract=off)
