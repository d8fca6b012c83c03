# The teaching page's server (issue 17): the JSON API (api.h, request.h) and its HTTP side
# (http.h: Debian's libcpp-httplib-dev, a compiled library whose pkg-config flags must be used
# to match its build), scene pictures as PNG (cairo).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)
oe3d_add_module(server DEPS io scene memory
  PRIVATE_LIBS PkgConfig::CAIRO PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
