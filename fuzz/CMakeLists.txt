# libFuzzer targets over the in-memory readers (ParsePcd, ParsePly): oe3d_pcd_fuzz, oe3d_ply_fuzz.
#
# Built from the top level with -DOE3D_BUILD_FUZZERS=ON, or on its own (as scripts/fuzz does,
# so that a half-written module elsewhere cannot stop fuzzing): cmake -S fuzz -B build-fuzz
# -DCMAKE_CXX_COMPILER=clang++. The io sources are compiled again here with AddressSanitizer
# and coverage instrumentation; the library proper is never built with them.
cmake_minimum_required(VERSION 3.25)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(oe3d_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "The fuzzers need clang (-fsanitize=fuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++")
endif()
find_package(liblzf REQUIRED)

get_filename_component(oe3d_root ${CMAKE_CURRENT_SOURCE_DIR} DIRECTORY)
file(GLOB io_sources CONFIGURE_DEPENDS ${oe3d_root}/src/io/*.cpp)
add_library(oe3d_io_fuzzing STATIC ${io_sources})
target_include_directories(oe3d_io_fuzzing PUBLIC ${oe3d_root}/include)
target_compile_features(oe3d_io_fuzzing PUBLIC cxx_std_20)
target_compile_options(oe3d_io_fuzzing PUBLIC -g -O1 -fno-omit-frame-pointer
  -fsanitize=address,undefined,fuzzer-no-link)
target_link_options(oe3d_io_fuzzing PUBLIC -fsanitize=address,undefined)
target_link_libraries(oe3d_io_fuzzing PUBLIC Eigen3::Eigen PRIVATE liblzf::liblzf)

foreach(format pcd ply)
  add_executable(oe3d_${format}_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/${format}_fuzz.cpp)
  target_link_libraries(oe3d_${format}_fuzz PRIVATE oe3d_io_fuzzing)
  target_compile_options(oe3d_${format}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(oe3d_${format}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
