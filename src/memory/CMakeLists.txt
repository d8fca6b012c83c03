find_package(SQLite3 REQUIRED)
oe3d_add_module(memory DEPS learning PRIVATE_LIBS SQLite::SQLite3)
