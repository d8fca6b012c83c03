oe3d_add_module(scene DEPS features)
