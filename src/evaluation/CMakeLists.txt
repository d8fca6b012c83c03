oe3d_add_module(evaluation DEPS learning)
