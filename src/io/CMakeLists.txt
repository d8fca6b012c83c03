find_package(liblzf REQUIRED)
oe3d_add_module(io DEPS core PRIVATE_LIBS liblzf::liblzf)
