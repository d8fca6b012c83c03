# oe3d_server_tests: the API's parsers and logic called directly (request_test, api_test) and
# its HTTP side through a socket on 127.0.0.1 (http_test, with cpp-httplib's client).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)
oe3d_add_tests(server LIBS oe3d::memory PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)

# The page in a real browser: Debian's chromium driven by playwright-core (tests/browser).
# SKIPPED (exit 77) when node, chromium or playwright-core are missing, unless
# OE3D_REQUIRE_BROWSER=1 (or OE3D_REQUIRE_DATA=1 for the data) makes that a failure.
find_program(OE3D_NODE node)
add_test(NAME oe3d_serve_browser
  COMMAND ${CMAKE_COMMAND} -E env
    OE3D_CLI=$<TARGET_FILE:oe3d_cli> OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    OE3D_NODE=${OE3D_NODE}
    sh ${PROJECT_SOURCE_DIR}/tests/browser/run.sh)
set_tests_properties(oe3d_serve_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)

# The server under 8 clients and slow ones for 30 s (experiments/soak/soak.py; the 10-minute run
# by hand: docs/faults.md). SKIPPED (exit 77) without the mOSD scenes unless OE3D_REQUIRE_DATA=1.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME oe3d_serve_soak
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/experiments/soak/soak.py
      --oe3d $<TARGET_FILE:oe3d_cli> --duration 30 --warmup 15 --rss-margin 0.25)
  set_tests_properties(oe3d_serve_soak PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
