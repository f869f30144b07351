#pragma once

/// @file
/// An 8-bit RGBA image in memory, as produced by the Renderer and read or written by
/// png_writer.h.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace reflex::render {

/// An RGBA8 image: `rgba` holds width * height * 4 bytes, row by row from the top row down,
/// each pixel as R, G, B, A (not premultiplied).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;

  Image() = default;
  /// An image of the given size with every byte zero.
  Image(int w, int h) : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4, 0) {}

  /// The first of the four bytes of pixel (x, y), y = 0 being the top row. Unchecked.
  std::uint8_t* pixel(int x, int y) { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
  const std::uint8_t* pixel(int x, int y) const {
    return &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
  }
};

}  // namespace reflex::render
