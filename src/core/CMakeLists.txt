oe3d_add_module(core LIBS Eigen3::Eigen Threads::Threads)
