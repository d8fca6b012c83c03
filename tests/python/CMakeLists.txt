# The Python suite (pytest, Debian python3-pytest) on the module of this build, against the
# oe3d program of this build: one ctest test, oe3d_python_tests.
add_test(NAME oe3d_python_tests
  COMMAND ${OE3D_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(oe3d_python_tests PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;OE3D_CLI=$<TARGET_FILE:oe3d_cli>;OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 600)
