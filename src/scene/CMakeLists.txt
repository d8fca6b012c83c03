find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
oe3d_add_module(scene DEPS features learning PRIVATE_LIBS PkgConfig::CAIRO)
