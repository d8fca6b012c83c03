# A separate project that uses an installed oe3d the way a robot's code would:
#   cmake -S tests/install_consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.25)
project(oe3d_consumer CXX)
find_package(oe3d REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE oe3d::oe3d)
