# Developer tools that exercise the library end to end (not installed).
add_executable(oe3d_example_crossval crossval_restaurant.cpp)
target_link_libraries(oe3d_example_crossval PRIVATE oe3d::evaluation oe3d::io)
oe3d_set_warnings(oe3d_example_crossval)
