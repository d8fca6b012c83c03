oe3d_add_module(learning DEPS representation)
