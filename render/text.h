#pragma once

/// @file
/// Text drawn into an Image on the CPU with FreeType: anti-aliased glyphs of a scalable font
/// (DejaVu Sans by default, found through fontconfig by family name), alpha-blended onto the
/// pixels, over an optional translucent box. Used for the Renderer's captions.
///
/// Conventions: every length is in image pixels; (0, 0) is the top-left pixel, x grows to the
/// right and y downwards (as in Image). A single line is placed by its baseline: DrawText's
/// (x, baseline_y) is the left end of the baseline, glyphs rise above it (by up to
/// LineMetrics::ascender) and descend below it (by up to LineMetrics::descender). A block is
/// placed by the top-left corner of its box.
///
/// Text is UTF-8. Invalid UTF-8 (a stray continuation byte, a truncated or overlong sequence, a
/// surrogate, a code point above U+10FFFF) is refused with reflex::InputError naming the byte
/// offset, before anything is drawn. A character the font lacks is drawn as the font's missing-
/// glyph box. Drawing is deterministic: the same text, font file, size and image give the same
/// bytes. Pixels outside the image are clipped; nothing is written out of bounds.
///
/// Threading: a Font is not thread-safe (FreeType faces are not); use one per thread (each
/// Renderer owns one). Finding and reading the font file happens once per process and family
/// (under a lock); creating further Fonts and drawing do no file I/O.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "render/image.h"

namespace reflex::render {

/// An 8-bit RGBA colour (not premultiplied); alpha 255 is opaque.
using Rgba8 = std::array<std::uint8_t, 4>;

/// Vertical metrics of a font at one size, in whole pixels (rounded outwards).
struct LineMetrics {
  int ascender = 0;     ///< Height above the baseline that the tallest glyphs reach.
  int descender = 0;    ///< Depth below the baseline (positive), e.g. of 'g', 'p'.
  int line_height = 0;  ///< Baseline-to-baseline distance of consecutive lines.
};

/// A scalable font face loaded into memory, with a cache of rendered glyphs.
/// Not copyable; movable.
class Font {
 public:
  /// The face that fontconfig matches for `family` (e.g. "DejaVu Sans", Debian package
  /// fonts-dejavu-core).
  /// @throws std::runtime_error if fontconfig has no font of that family (its best match being of
  /// another family), or FreeType cannot load the file; the message names the family, the file
  /// and the Debian package to install.
  explicit Font(const std::string& family = "DejaVu Sans");
  /// The face in the font file `path` (face index 0).
  /// @throws std::runtime_error naming the path if it cannot be read or is not a font.
  static Font FromFile(const std::string& path);
  ~Font();
  Font(Font&&) noexcept;
  Font& operator=(Font&&) noexcept;
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  /// The font file and the face's family name (for messages and tests).
  const std::string& file() const;
  const std::string& family() const;

  /// Metrics at `size_px`, the em size in pixels (FreeType's pixel size; DejaVu Sans's capitals
  /// are about 0.73 size_px tall, its lines about 1.17 size_px apart).
  /// @throws reflex::InputError if size_px is outside [1, kMaxTextSizePx].
  LineMetrics Metrics(int size_px);

  /// Advance width of the UTF-8 `text` at `size_px` (the pen's travel, kerning included): where
  /// the next character would start if the text began at x = 0.
  /// @throws reflex::InputError for invalid UTF-8 or a size outside [1, kMaxTextSizePx].
  int TextWidth(std::string_view text, int size_px);

  /// Draws one line of UTF-8 `text` with the left end of its baseline at (x, baseline_y), each
  /// glyph's coverage times rgba's alpha blended over the image ("over" compositing of
  /// non-premultiplied colours). Pixels outside the image are skipped.
  /// @return the advance width (as TextWidth).
  /// @throws reflex::InputError for invalid UTF-8, a size outside [1, kMaxTextSizePx] or a null
  /// image (nothing is drawn then).
  int DrawText(Image* image, std::string_view text, int x, int baseline_y, int size_px,
               const Rgba8& rgba);

  struct Impl;  ///< Opaque (text.cc).

 private:
  explicit Font(std::unique_ptr<Impl> impl);
  friend struct FontAccess;  // text.cc's layout reads the glyph advances.
  std::unique_ptr<Impl> impl_;
};

/// Largest accepted text size, in pixels.
inline constexpr int kMaxTextSizePx = 512;

/// What a block does with a line wider than the space it has.
enum class TextOverflow {
  kWrap,      ///< Break it before the last word that fits (within a word if none fits).
  kEllipsis,  ///< Cut it and end it with "…".
};

/// The look of a text block.
struct TextBlockStyle {
  int size_px = 18;  ///< Em size in pixels, in [1, kMaxTextSizePx].
  Rgba8 text_rgba = {255, 255, 255, 255};
  Rgba8 box_rgba = {16, 18, 24, 170};  ///< The box behind the text; alpha 0 draws none.
  int padding_px = -1;                 ///< Box edge to text; < 0: max(2, size_px / 3).
  /// Widest box; <= 0: the image width less twice the block's x (as wide as the image allows
  /// with the same margin on both sides). Never less than the padding plus one glyph.
  int max_width_px = 0;
  TextOverflow overflow = TextOverflow::kWrap;
};

/// A laid-out block: the lines as drawn (after wrapping or cutting), and its box.
struct TextBlock {
  std::vector<std::string> lines;  ///< UTF-8; a cut line ends with "…".
  int x = 0, y = 0;                ///< Top-left corner of the box.
  int width = 0, height = 0;       ///< Box size: the widest line and the lines, plus padding.
  int padding = 0;
  int first_baseline_y = 0;  ///< Baseline of lines[0]; line i's is i * line_height below.
  int line_height = 0;
};

/// Lays `lines` out as a block with its box's top-left corner at (x, y) in an image
/// `image_width` wide (only the width limit depends on it). Empty input lines are kept (as blank
/// lines); an empty `lines` gives an empty block (width = height = 0).
/// @throws reflex::InputError for invalid UTF-8 (naming the line) or a bad style.
TextBlock LayoutTextBlock(Font& font, const std::vector<std::string>& lines, int x, int y,
                          int image_width, const TextBlockStyle& style = {});

/// Lays out (as LayoutTextBlock) and draws the block: the box, then each line. Everything is
/// checked before the first pixel is written. Pixels outside the image are clipped.
/// @return the block as drawn.
/// @throws reflex::InputError as LayoutTextBlock, or for a null image.
TextBlock DrawTextBlock(Font& font, const std::vector<std::string>& lines, int x, int y,
                        const TextBlockStyle& style, Image* image);

/// Decodes UTF-8 into code points.
/// @throws reflex::InputError "<what>: not valid UTF-8 at byte <offset> (...)" if it is not.
std::u32string DecodeUtf8(std::string_view text, const std::string& what = "text");

/// The default caption size for an image `image_height` pixels tall: height / 26 rounded, at
/// least 13 (18 px at 480, 42 px at 1080, 13 px at 240), so that a caption stays legible when
/// the image is shown at 70 % of its size (the floor: 13 px shown at 70 % is 9 px).
int CaptionSizePx(int image_height);

}  // namespace reflex::render
