#pragma once

/// @file
/// A built-in 5x7 bitmap font for printable ASCII (Reflex's own glyph design), used to draw
/// captions straight into an Image, independent of OpenGL and of any font package.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "render/image.h"

namespace reflex::render {

/// Glyph cell size in font pixels: 5 x 7 glyphs in a 6 x 9 cell (1 column and 2 rows spacing).
inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kCellWidth = 6;
inline constexpr int kCellHeight = 9;

/// The 7 rows of the glyph of `c`, top row first; bit 4 of each row is the leftmost pixel.
/// Characters outside ' '..'~' map to '?'.
const std::array<std::uint8_t, kGlyphHeight>& Glyph(char c);

/// Width and height in image pixels of the text block `lines` at `scale`.
int TextBlockWidth(const std::vector<std::string>& lines, int scale);
int TextBlockHeight(const std::vector<std::string>& lines, int scale);

/// Draws `lines` with their top-left corner at (x, y) in `image`, over a translucent dark box
/// (with a margin of `scale` * 3 pixels), in `text_rgba`. Pixels outside the image are clipped.
void DrawTextBlock(const std::vector<std::string>& lines, int x, int y, int scale,
                   const std::array<std::uint8_t, 4>& text_rgba, Image* image);

}  // namespace reflex::render
