# As oe3d_add_benchmarks(memory), plus the path of the built `oe3d` program for the
# command-line latency benchmarks, and SQLite to write a memory in the old (schema 1) format.
find_package(SQLite3 REQUIRED)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
foreach(source IN LISTS sources)
  get_filename_component(stem ${source} NAME_WE)
  add_executable(oe3d_${stem} ${source})
  target_link_libraries(oe3d_${stem} PRIVATE oe3d::memory oe3d::io oe3d_test_support
    benchmark::benchmark SQLite::SQLite3)
  target_compile_definitions(oe3d_${stem} PRIVATE OE3D_CLI_PATH="$<TARGET_FILE:oe3d_cli>")
  add_dependencies(oe3d_${stem} oe3d_cli)
  oe3d_set_warnings(oe3d_${stem})
endforeach()

# The memory growth benchmark's builder (benchmarks/memory/growth.sh runs it).
add_executable(oe3d_memory_growth growth_memory.cpp)
target_link_libraries(oe3d_memory_growth PRIVATE oe3d::memory oe3d::evaluation oe3d::io)
target_include_directories(oe3d_memory_growth PRIVATE ${PROJECT_SOURCE_DIR}/src)  # agent_probe.h
oe3d_set_warnings(oe3d_memory_growth)
