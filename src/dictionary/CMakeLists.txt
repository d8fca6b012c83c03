oe3d_add_module(dictionary DEPS core)
