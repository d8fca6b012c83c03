oe3d_add_module(representation DEPS features dictionary topics)
