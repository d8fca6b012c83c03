# Two programs (drawing_commands.h): oe3d, every command but the two that draw, without cairo
# and cpp-httplib (linked --as-needed, so their libraries are not loaded at start-up), and
# oe3d-full, every command; oe3d hands `scene` and `serve` to oe3d-full beside it.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
set(drawing_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/commands/scene.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/commands/scene_options.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/commands/serve.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/commands/catalogue.cpp)
set(light_sources ${command_sources})
list(REMOVE_ITEM light_sources ${drawing_sources})
find_package(nlohmann_json 3 REQUIRED)

# Each command is compiled once, into one of two object libraries both programs link.
add_library(oe3d_cli_commands OBJECT ${light_sources})
add_library(oe3d_cli_drawing_commands OBJECT ${drawing_sources})
# `oe3d serve` finds the page in the source tree, else installed beside the program.
target_compile_definitions(oe3d_cli_drawing_commands PRIVATE
  OE3D_WEB_DIR="${PROJECT_SOURCE_DIR}/web")
# `oe3d catalogue` finds its table in the source tree, else installed beside the program.
target_compile_definitions(oe3d_cli_drawing_commands PRIVATE
  OE3D_CATALOGUE_DIR="${PROJECT_SOURCE_DIR}/catalogue")

add_executable(oe3d_cli_full main.cpp)
set_target_properties(oe3d_cli_full PROPERTIES OUTPUT_NAME oe3d-full)
target_link_libraries(oe3d_cli_full PRIVATE oe3d_cli_commands oe3d_cli_drawing_commands)
add_executable(oe3d_cli main.cpp forward.cpp)
set_target_properties(oe3d_cli PROPERTIES OUTPUT_NAME oe3d)
target_link_libraries(oe3d_cli PRIVATE oe3d_cli_commands)
target_compile_definitions(oe3d_cli PRIVATE OE3D_FORWARD_DRAWING=1)
target_link_options(oe3d_cli PRIVATE -Wl,--as-needed)
# Building oe3d builds oe3d-full: the drawing commands need it beside oe3d.
add_dependencies(oe3d_cli oe3d_cli_full)
foreach(target oe3d_cli_commands oe3d_cli_drawing_commands oe3d_cli oe3d_cli_full)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE oe3d::oe3d nlohmann_json::nlohmann_json)
  oe3d_set_warnings(${target})
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/oe3d/web)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/catalogue/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/oe3d/catalogue)
install(TARGETS oe3d_cli oe3d_cli_full RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
