# Command-line tests: run the built `oe3d` program as a user would (exit codes, --json output,
# one-line error messages, files left untouched).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT sources)
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
add_executable(oe3d_apps_tests ${sources})
target_link_libraries(oe3d_apps_tests PRIVATE oe3d_test_support GTest::gtest GTest::gtest_main
  nlohmann_json::nlohmann_json SQLite::SQLite3)
target_compile_definitions(oe3d_apps_tests PRIVATE OE3D_CLI_PATH="$<TARGET_FILE:oe3d_cli>")
add_dependencies(oe3d_apps_tests oe3d_cli)
oe3d_set_warnings(oe3d_apps_tests)
gtest_discover_tests(oe3d_apps_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# Every command's --help: one spelling per agent parameter and one meaning per shared option.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME oe3d_cli_vocabulary
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_vocabulary.py
      $<TARGET_FILE:oe3d_cli>)
else()
  message(WARNING "python3 not found: the oe3d_cli_vocabulary test is not registered")
endif()
