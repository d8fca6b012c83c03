# libFuzzer targets over the in-memory readers and the decoders a memory file feeds:
#   oe3d_pcd_fuzz, oe3d_ply_fuzz        ParsePcd, ParsePly and ParsePlyMesh
#   oe3d_obj_fuzz                       ParseObj with its MTL files and textures (obj_input.h)
#   oe3d_wrgbd_crop_fuzz                ParseWrgbdCrop (libpng, loc text, mask, depth band)
#   oe3d_agent_load_fuzz                Agent::Load (state blob + instance features)
#   oe3d_agent_caches_fuzz              Agent::LoadWithoutFeatures (state + caches blobs)
#   oe3d_server_request_fuzz            oe3d serve's request parsers (server/request.h)
# and oe3d_make_agent_seeds, oe3d_make_crop_seeds, which write the seeds of the agent targets
# (agent_inputs.h) and of the crop target (wrgbd_crop_input.h).
#
# Built from the top level with -DOE3D_BUILD_FUZZERS=ON, or on its own (as scripts/fuzz does,
# so that a half-written module elsewhere cannot stop fuzzing): cmake -S fuzz -B build-fuzz
# -DCMAKE_CXX_COMPILER=clang++. The sources are compiled again here with AddressSanitizer,
# UBSan and coverage instrumentation; the library proper is never built with them.
cmake_minimum_required(VERSION 3.25)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(oe3d_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(Threads REQUIRED)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "The fuzzers need clang (-fsanitize=fuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++")
endif()
find_package(liblzf REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(JPEG REQUIRED)

get_filename_component(oe3d_root ${CMAKE_CURRENT_SOURCE_DIR} DIRECTORY)

# oe3d_<name>_fuzzing: the sources of the given modules, instrumented.
function(oe3d_add_fuzzing_library name)
  set(sources)
  foreach(module IN LISTS ARGN)
    file(GLOB module_sources CONFIGURE_DEPENDS ${oe3d_root}/src/${module}/*.cpp)
    list(APPEND sources ${module_sources})
  endforeach()
  add_library(oe3d_${name}_fuzzing STATIC ${sources})
  target_include_directories(oe3d_${name}_fuzzing PUBLIC ${oe3d_root}/include)
  target_compile_features(oe3d_${name}_fuzzing PUBLIC cxx_std_20)
  target_compile_options(oe3d_${name}_fuzzing PUBLIC -g -O1 -fno-omit-frame-pointer
    -fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all)
  target_link_options(oe3d_${name}_fuzzing PUBLIC -fsanitize=address,undefined
    -fno-sanitize-recover=all)
  target_link_libraries(oe3d_${name}_fuzzing PUBLIC Eigen3::Eigen)
endfunction()

oe3d_add_fuzzing_library(io io)
target_link_libraries(oe3d_io_fuzzing PRIVATE liblzf::liblzf PNG::PNG PkgConfig::LIBDEFLATE
  JPEG::JPEG)
oe3d_add_fuzzing_library(agent core features dictionary topics representation learning)
target_link_libraries(oe3d_agent_fuzzing PUBLIC Threads::Threads)
# The server's request parsers: request.cpp alone (nlohmann-json is header-only), with io.
find_package(nlohmann_json 3 REQUIRED)
add_library(oe3d_server_fuzzing STATIC ${oe3d_root}/src/server/request.cpp)
target_link_libraries(oe3d_server_fuzzing PUBLIC oe3d_io_fuzzing nlohmann_json::nlohmann_json)

function(oe3d_add_fuzzer name library)
  add_executable(oe3d_${name}_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cpp)
  target_link_libraries(oe3d_${name}_fuzz PRIVATE ${library})
  target_compile_options(oe3d_${name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(oe3d_${name}_fuzz PRIVATE -fsanitize=fuzzer)
endfunction()

oe3d_add_fuzzer(pcd oe3d_io_fuzzing)
oe3d_add_fuzzer(ply oe3d_io_fuzzing)
oe3d_add_fuzzer(obj oe3d_io_fuzzing)
oe3d_add_fuzzer(wrgbd_crop oe3d_io_fuzzing)
oe3d_add_fuzzer(agent_load oe3d_agent_fuzzing)
oe3d_add_fuzzer(agent_caches oe3d_agent_fuzzing)
oe3d_add_fuzzer(server_request oe3d_server_fuzzing)
add_executable(oe3d_make_agent_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_agent_seeds.cpp)
target_link_libraries(oe3d_make_agent_seeds PRIVATE oe3d_agent_fuzzing)
add_executable(oe3d_make_crop_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_crop_seeds.cpp)
target_include_directories(oe3d_make_crop_seeds PRIVATE ${oe3d_root}/tests/support)
target_link_libraries(oe3d_make_crop_seeds PRIVATE oe3d_io_fuzzing PNG::PNG)
