# Helpers shared by every module: one library target per module, with the project's warnings.
#
#   oe3d_add_module(<name> [DEPS module...] [LIBS target...] [PRIVATE_LIBS target...])
#
# builds src/<name>/*.cpp into oe3d_<name> (alias oe3d::<name>), public headers in
# include/oe3d/<name>/. DEPS are other oe3d modules (by short name), LIBS public link targets.

function(oe3d_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion -Wnon-virtual-dtor -Woverloaded-virtual)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 reports _mm512_undefined_ps() inside Eigen's AVX-512 packets (-march=native) as
    # "maybe uninitialized": a false positive in the compiler's own intrinsics header.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  if(OE3D_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

function(oe3d_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT sources)
    # A module whose sources have not landed yet is header-only for now.
    add_library(oe3d_${name} INTERFACE)
    set(scope INTERFACE)
  else()
    add_library(oe3d_${name} ${sources})
    set(scope PUBLIC)
    oe3d_set_warnings(oe3d_${name})
    target_link_libraries(oe3d_${name} PRIVATE ${ARG_PRIVATE_LIBS})
    # Private headers: src/<module>/*.h, included as "<module>/<header>.h" (core's machinery,
    # e.g. core/param_table.h, is shared by every module this way; none is installed).
    target_include_directories(oe3d_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  endif()
  add_library(oe3d::${name} ALIAS oe3d_${name})
  set_target_properties(oe3d_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME oe3d_${name})
  target_include_directories(oe3d_${name} ${scope}
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(oe3d_${name} ${scope} cxx_std_20)
  foreach(dep IN LISTS ARG_DEPS)
    target_link_libraries(oe3d_${name} ${scope} oe3d_${dep})
  endforeach()
  target_link_libraries(oe3d_${name} ${scope} ${ARG_LIBS})
  install(TARGETS oe3d_${name} EXPORT oe3dTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# tests/<module>/*_test.cpp -> one GoogleTest program oe3d_<module>_tests.
function(oe3d_add_tests module)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${module}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(oe3d_${module}_tests ${sources})
  target_link_libraries(oe3d_${module}_tests PRIVATE oe3d::${module} oe3d_test_support
    GTest::gtest GTest::gtest_main ${ARG_LIBS})
  target_include_directories(oe3d_${module}_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
  oe3d_set_warnings(oe3d_${module}_tests)
  gtest_discover_tests(oe3d_${module}_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# benchmarks/<module>/*_benchmark.cpp -> one program each, oe3d_<name>_benchmark.
function(oe3d_add_benchmarks module)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/benchmarks/${module}/*_benchmark.cpp)
  foreach(source IN LISTS sources)
    get_filename_component(stem ${source} NAME_WE)
    add_executable(oe3d_${stem} ${source})
    target_link_libraries(oe3d_${stem} PRIVATE oe3d::${module} oe3d_test_support
      benchmark::benchmark ${ARG_LIBS})
    target_include_directories(oe3d_${stem} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    oe3d_set_warnings(oe3d_${stem})
  endforeach()
endfunction()
