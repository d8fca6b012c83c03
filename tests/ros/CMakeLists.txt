# The ROS node's tests (docs/ros.md).
#   oe3d_ros_tests  GoogleTest, no ROS runtime: the parameters against the command line's, the
#                   PointCloud2 decoding and bad clouds, the pipeline against `oe3d scene
#                   recognize`'s way and its teaching.
#   oe3d_ros_node   the node with a real roscore on a free loopback port, the mOSD learn scenes
#                   played from a bag (node_test.py). SKIPPED (77) where ROS was not found at
#                   configure time, a failure with OE3D_REQUIRE_ROS=1 (as .ci/run sets it).
if(OE3D_BUILD_ROS AND OE3D_ROS_BUILT)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  add_executable(oe3d_ros_tests ${sources})
  target_link_libraries(oe3d_ros_tests PRIVATE oe3d_ros_bridge oe3d::oe3d oe3d_test_support
    GTest::gtest GTest::gtest_main)
  target_compile_definitions(oe3d_ros_tests PRIVATE OE3D_CLI="$<TARGET_FILE:oe3d_cli>"
    OE3D_SOURCE_TREE="${PROJECT_SOURCE_DIR}")
  add_dependencies(oe3d_ros_tests oe3d_cli)
  oe3d_set_warnings(oe3d_ros_tests)
  gtest_discover_tests(oe3d_ros_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

  add_test(NAME oe3d_ros_node
    COMMAND ${OE3D_ROS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/node_test.py
      --oe3d $<TARGET_FILE:oe3d_cli> --node $<TARGET_FILE:oe3d_ros>
      --cloud-tool $<TARGET_FILE:oe3d_ros_cloud>
      --python-path ${PROJECT_BINARY_DIR}/ros/python)
  set_tests_properties(oe3d_ros_node PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
    ENVIRONMENT "OE3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
else()
  add_test(NAME oe3d_ros_node COMMAND sh -c
    "if [ \"$OE3D_REQUIRE_ROS\" = 1 ]; then echo 'FAILED: OE3D_REQUIRE_ROS=1 but ROS 1 was not found when this build was configured (scripts/setup --ros, then configure again)'; exit 1; fi; echo 'SKIPPED: ROS 1 was not found when this build was configured (scripts/setup --ros installs it)'; exit 77")
  set_tests_properties(oe3d_ros_node PROPERTIES SKIP_RETURN_CODE 77)
endif()
