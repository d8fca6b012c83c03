find_package(liblzf REQUIRED)
find_package(PNG REQUIRED)  # Debian libpng-dev: the Washington RGB-D crops (wrgbd_crop.h)
oe3d_add_module(io DEPS core PRIVATE_LIBS liblzf::liblzf PNG::PNG)
