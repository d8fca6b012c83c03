oe3d_add_module(features DEPS io)
