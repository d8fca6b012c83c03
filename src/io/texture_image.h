// Private to src/io: mesh textures decoded from PNG (png_image.h) or JPEG (libjpeg) bytes.
//
// The format is told by the file's signature, not its name. PNG: every layout the PNG decoder
// reads (grey and palette images become RGB, alpha and a palette's transparency are dropped,
// 16-bit samples keep their high byte). JPEG: baseline and progressive, grey, YCbCr, RGB, CMYK
// and YCCK (Adobe's inverted CMYK, converted to RGB by multiplication); any libjpeg warning
// (corrupt or truncated data) is an error, so that a damaged texture is never half grey.
//
// Threading: free functions without shared state.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "oe3d/io/mesh.h"

namespace oe3d::io::detail {

// Textures larger than this on either side are refused before decoding.
constexpr int kMaxTextureSide = 8192;

// The image in `bytes`; `name` names it in messages and becomes Texture::name. FormatError
// ("<name>: ...", one line) for anything else than a PNG or JPEG image of at most
// kMaxTextureSide x kMaxTextureSide pixels, or corrupt image data.
Texture DecodeTexture(std::span<const std::uint8_t> bytes, const std::string& name);

}  // namespace oe3d::io::detail
