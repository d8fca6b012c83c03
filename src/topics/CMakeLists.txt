oe3d_add_module(topics DEPS dictionary)
