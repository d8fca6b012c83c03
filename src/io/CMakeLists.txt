find_package(liblzf REQUIRED)
find_package(PNG REQUIRED)  # Debian libpng-dev: the Washington RGB-D crops (wrgbd_crop.h)
# Debian libdeflate-dev: the crops' PNG image data inflated in one call (png_image.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# Debian libzip-dev: Sweet Home 3D furniture catalogues, read in place (furniture_catalog.h)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
oe3d_add_module(io DEPS core PRIVATE_LIBS liblzf::liblzf PNG::PNG PkgConfig::LIBDEFLATE
  PkgConfig::LIBZIP)
