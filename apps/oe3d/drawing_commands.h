// The commands that draw (scene pictures, cairo), serve the teaching page (cpp-httplib,
// OpenSSL) or read the furniture catalogues' zip files (libzip, which loads OpenSSL's libcrypto)
// live in a second program, oe3d-full, installed beside oe3d: loading those libraries
// costs every command about 8.5 ms of start-up (docs/memory.md, "Start-up of every command"),
// so oe3d itself does not link them and hands these commands to oe3d-full with the same
// arguments (forward.cpp). oe3d-full is the whole program, every command included.
#pragma once

namespace oe3d::cli {

struct DrawingCommand {
    const char* name;
    const char* description;
};

inline constexpr DrawingCommand kSceneCommand{
    "scene", "Table-top scenes: segment, recognize and teach objects (paper section V-C)"};
inline constexpr DrawingCommand kServeCommand{
    "serve", "The teaching page: a local web server to teach and recognize scenes"};
inline constexpr DrawingCommand kCatalogueCommand{
    "catalogue",
    "Sweet Home 3D models sorted into categories, rendered as object views (oe3d catalogue list "
    "| render)"};
inline constexpr DrawingCommand kDrawingCommands[] = {kSceneCommand, kServeCommand,
                                                      kCatalogueCommand};

// The program that runs the drawing commands.
inline constexpr char kFullProgram[] = "oe3d-full";

}  // namespace oe3d::cli
