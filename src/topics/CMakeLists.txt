oe3d_add_module(topics DEPS dictionary)
# The sampler's SIMD and scalar paths must round identically: never fuse a*b+c.
target_compile_options(oe3d_topics PRIVATE -ffp-contract=off)
