oe3d_add_module(camera DEPS io core)
