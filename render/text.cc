#include "render/text.h"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <fontconfig/fontconfig.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include "ik/errors.h"

namespace reflex::render {
namespace {

constexpr char32_t kEllipsis = U'\u2026';
// The glyph cache is emptied at the start of a call once it holds more than this many bytes of
// coverage (a caption at 18 px needs a few kB; the bound only matters for huge or varied text).
constexpr std::size_t kMaxCacheBytes = 8u << 20;

// A font file in memory, shared (read-only) by every Font made from it: FreeType never writes
// into a memory face's buffer.
struct FontData {
  std::string file;
  int face_index = 0;
  std::vector<FT_Byte> bytes;
};

std::vector<FT_Byte> ReadFile(const std::string& path) {
  std::vector<FT_Byte> bytes;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
  if (file != nullptr) {
    FT_Byte buffer[1 << 16];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof(buffer), file.get())) > 0) {
      bytes.insert(bytes.end(), buffer, buffer + n);
    }
    if (std::ferror(file.get()) != 0) bytes.clear();
  }
  if (bytes.empty()) {
    throw std::runtime_error("font file '" + path + "' cannot be read (missing or empty)");
  }
  return bytes;
}

// The file and face index that fontconfig matches for `family`, from a configuration of our own
// that is destroyed afterwards.
std::pair<std::string, int> MatchFamily(const std::string& family) {
  const std::string fix =
      "; install the Debian package that provides it (DejaVu Sans: fonts-dejavu-core)";
  std::unique_ptr<FcConfig, void (*)(FcConfig*)> config(FcInitLoadConfigAndFonts(),
                                                        FcConfigDestroy);
  if (config == nullptr) {
    throw std::runtime_error("fontconfig cannot load its configuration to find font family '" +
                             family + "'" + fix);
  }
  std::unique_ptr<FcPattern, void (*)(FcPattern*)> pattern(FcPatternCreate(), FcPatternDestroy);
  FcPatternAddString(pattern.get(), FC_FAMILY, reinterpret_cast<const FcChar8*>(family.c_str()));
  FcPatternAddBool(pattern.get(), FC_SCALABLE, FcTrue);
  FcConfigSubstitute(config.get(), pattern.get(), FcMatchPattern);
  FcDefaultSubstitute(pattern.get());
  FcResult result = FcResultNoMatch;
  std::unique_ptr<FcPattern, void (*)(FcPattern*)> match(
      FcFontMatch(config.get(), pattern.get(), &result), FcPatternDestroy);
  if (match == nullptr) {
    throw std::runtime_error("fontconfig finds no font at all for family '" + family + "'" + fix);
  }
  // fontconfig always offers its best match, which is another family when the one asked for is
  // not installed: accept only the family itself.
  bool same_family = false;
  std::string offered;
  FcChar8* name = nullptr;
  for (int i = 0; FcPatternGetString(match.get(), FC_FAMILY, i, &name) == FcResultMatch; ++i) {
    if (i == 0) offered = reinterpret_cast<const char*>(name);
    same_family = same_family ||
                  FcStrCmpIgnoreCase(name, reinterpret_cast<const FcChar8*>(family.c_str())) == 0;
  }
  FcChar8* file = nullptr;
  int index = 0;
  if (!same_family || FcPatternGetString(match.get(), FC_FILE, 0, &file) != FcResultMatch) {
    throw std::runtime_error("fontconfig has no font of family '" + family + "' (its closest is '" +
                             offered + "')" + fix);
  }
  if (FcPatternGetInteger(match.get(), FC_INDEX, 0, &index) != FcResultMatch) index = 0;
  return {reinterpret_cast<const char*>(file), index};
}

// Finding and reading font files happens once per process and key, under a lock; afterwards
// every Font shares the bytes.
std::shared_ptr<const FontData> CachedFontData(const std::string& family_or_path, bool is_path) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const FontData>> cache;
  const std::string key = (is_path ? "file:" : "family:") + family_or_path;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  auto data = std::make_shared<FontData>();
  if (is_path) {
    data->file = family_or_path;
  } else {
    std::tie(data->file, data->face_index) = MatchFamily(family_or_path);
  }
  data->bytes = ReadFile(data->file);
  cache.emplace(key, data);
  return data;
}

void CheckSize(int size_px) {
  if (size_px < 1 || size_px > kMaxTextSizePx) {
    throw InputError("text size " + std::to_string(size_px) + " px is outside [1, " +
                     std::to_string(kMaxTextSizePx) + "]");
  }
}

// "Over" compositing of colour `rgb` with coverage `a` onto a non-premultiplied pixel.
inline void Blend(std::uint8_t* p, const Rgba8& rgb, int a) {
  if (a <= 0) return;
  const int keep = 255 - a;
  for (int c = 0; c < 3; ++c)
    p[c] = static_cast<std::uint8_t>((rgb[c] * a + p[c] * keep + 127) / 255);
  p[3] = static_cast<std::uint8_t>(a + (p[3] * keep + 127) / 255);
}

// [lo, hi) clamped to [0, limit), in 64 bits so that no int position can overflow.
inline std::pair<int, int> Clip(long long lo, long long hi, int limit) {
  return {static_cast<int>(std::clamp<long long>(lo, 0, limit)),
          static_cast<int>(std::clamp<long long>(hi, 0, limit))};
}

void FillRect(Image* image, long long x, long long y, long long w, long long h, const Rgba8& rgba) {
  if (rgba[3] == 0) return;
  const auto [x0, x1] = Clip(x, x + w, image->width);
  const auto [y0, y1] = Clip(y, y + h, image->height);
  if (x0 >= x1) return;
  for (int yy = y0; yy < y1; ++yy) {
    std::uint8_t* p = image->pixel(x0, yy);
    for (int xx = x0; xx < x1; ++xx, p += 4) Blend(p, rgba, rgba[3]);
  }
}

void AppendUtf8(char32_t c, std::string* out) {
  if (c < 0x80) {
    out->push_back(static_cast<char>(c));
  } else if (c < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (c >> 6)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else if (c < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (c >> 12)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (c >> 18)));
    out->push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  }
}

std::string EncodeUtf8(std::u32string_view text) {
  std::string out;
  for (char32_t c : text) AppendUtf8(c, &out);
  return out;
}

}  // namespace

std::u32string DecodeUtf8(std::string_view text, const std::string& what) {
  std::u32string out;
  out.reserve(text.size());
  std::size_t i = 0;
  auto fail = [&](const std::string& why) {
    char byte[8];
    std::snprintf(byte, sizeof(byte), "0x%02X", static_cast<unsigned char>(text[i]));
    throw InputError(what + ": not valid UTF-8 at byte " + std::to_string(i) + " (" + byte + ": " +
                     why + "); write the text in UTF-8");
  };
  while (i < text.size()) {
    const unsigned char b0 = static_cast<unsigned char>(text[i]);
    if (b0 < 0x80) {
      out.push_back(b0);
      ++i;
      continue;
    }
    int length = 0;
    char32_t c = 0;
    if (b0 >= 0xC2 && b0 <= 0xDF) {
      length = 2;
      c = b0 & 0x1F;
    } else if (b0 >= 0xE0 && b0 <= 0xEF) {
      length = 3;
      c = b0 & 0x0F;
    } else if (b0 >= 0xF0 && b0 <= 0xF4) {
      length = 4;
      c = b0 & 0x07;
    } else {
      fail(b0 < 0xC0 ? "a continuation byte without a lead byte"
                     : "a byte that never occurs in UTF-8");
    }
    if (i + length > text.size()) fail("a sequence cut short by the end of the text");
    for (int k = 1; k < length; ++k) {
      const unsigned char b = static_cast<unsigned char>(text[i + k]);
      if ((b & 0xC0) != 0x80) fail("a sequence cut short by the next character");
      c = (c << 6) | (b & 0x3F);
    }
    if ((length == 3 && c < 0x800) || (length == 4 && c < 0x10000)) fail("an overlong encoding");
    if (c >= 0xD800 && c <= 0xDFFF) fail("a UTF-16 surrogate");
    if (c > 0x10FFFF) fail("a code point above U+10FFFF");
    out.push_back(c);
    i += length;
  }
  return out;
}

int CaptionSizePx(int image_height) {
  return std::max(13, static_cast<int>((static_cast<long long>(image_height) + 13) / 26));
}

namespace {

// A rendered glyph: its coverage bitmap (0..255, row by row) relative to the pen position on the
// baseline, and the pen's advance.
struct Glyph {
  FT_UInt index = 0;
  int left = 0;  // Bitmap's left edge minus the pen's x.
  int top = 0;   // Baseline minus the bitmap's top row (positive: above the baseline).
  int width = 0;
  int rows = 0;
  int advance = 0;
  std::vector<std::uint8_t> coverage;
};

// A glyph placed on a line: its pen x relative to the line's start.
struct Placed {
  const Glyph* glyph;
  int x;
};

}  // namespace

// ---- Font --------------------------------------------------------------------------------------

struct Font::Impl {
  std::shared_ptr<const FontData> data;
  std::string family;
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  int size_px = 0;  // The size FT_Set_Pixel_Sizes was last called with.
  // Keyed by size << 32 | code point; node-based, so references survive rehashing.
  std::unordered_map<std::uint64_t, Glyph> glyphs;
  std::size_t glyph_bytes = 0;

  explicit Impl(std::shared_ptr<const FontData> font_data) : data(std::move(font_data)) {
    if (FT_Init_FreeType(&library) != 0) {
      library = nullptr;
      throw std::runtime_error("FreeType cannot initialise (out of memory?)");
    }
    const FT_Error error =
        FT_New_Memory_Face(library, data->bytes.data(), static_cast<FT_Long>(data->bytes.size()),
                           data->face_index, &face);
    if (error != 0 || face == nullptr) {
      face = nullptr;
      FT_Done_FreeType(library);
      library = nullptr;
      throw std::runtime_error("FreeType cannot load the font file '" + data->file + "' (error " +
                               std::to_string(error) + "); it is not a font FreeType reads");
    }
    if (!FT_IS_SCALABLE(face) || FT_Select_Charmap(face, FT_ENCODING_UNICODE) != 0) {
      FT_Done_Face(face);
      FT_Done_FreeType(library);
      face = nullptr;
      library = nullptr;
      throw std::runtime_error("font file '" + data->file +
                               "' is not a scalable font with a Unicode character map");
    }
    family = face->family_name != nullptr ? face->family_name : "";
  }
  ~Impl() {
    if (face != nullptr) FT_Done_Face(face);
    if (library != nullptr) FT_Done_FreeType(library);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void SetSize(int px) {
    CheckSize(px);
    if (glyph_bytes > kMaxCacheBytes) {
      glyphs.clear();
      glyph_bytes = 0;
    }
    if (px == size_px) return;
    if (FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px)) != 0) {
      throw std::runtime_error("FreeType cannot scale '" + data->file + "' to " +
                               std::to_string(px) + " px");
    }
    size_px = px;
  }

  LineMetrics Metrics() const {
    const FT_Size_Metrics& m = face->size->metrics;
    LineMetrics out;
    out.ascender = static_cast<int>((m.ascender + 63) >> 6);
    out.descender = static_cast<int>((-m.descender + 63) >> 6);
    out.line_height = static_cast<int>((m.height + 63) >> 6);
    return out;
  }

  // The glyph of `c` at the current size (rendered on first use). Light hinting (vertical only)
  // keeps the outlines' shapes and snaps horizontal stems to whole pixels: crisp, not distorted.
  const Glyph& GlyphOf(char32_t c) {
    const std::uint64_t key = (static_cast<std::uint64_t>(size_px) << 32) | c;
    auto it = glyphs.find(key);
    if (it != glyphs.end()) return it->second;
    Glyph g;
    g.index = FT_Get_Char_Index(face, c);
    if (FT_Load_Glyph(face, g.index, FT_LOAD_TARGET_LIGHT) == 0 &&
        FT_Render_Glyph(face->glyph, FT_RENDER_MODE_LIGHT) == 0) {
      const FT_GlyphSlot slot = face->glyph;
      const FT_Bitmap& bitmap = slot->bitmap;
      g.advance = static_cast<int>((slot->advance.x + 32) >> 6);
      if (bitmap.pixel_mode == FT_PIXEL_MODE_GRAY && bitmap.buffer != nullptr) {
        g.left = slot->bitmap_left;
        g.top = slot->bitmap_top;
        g.width = static_cast<int>(bitmap.width);
        g.rows = static_cast<int>(bitmap.rows);
        g.coverage.resize(static_cast<std::size_t>(g.width) * g.rows);
        const int levels = std::max(2, static_cast<int>(bitmap.num_grays));
        for (int r = 0; r < g.rows; ++r) {
          const unsigned char* row = bitmap.buffer + static_cast<long>(r) * bitmap.pitch;
          for (int col = 0; col < g.width; ++col) {
            g.coverage[static_cast<std::size_t>(r) * g.width + col] =
                static_cast<std::uint8_t>(row[col] * 255 / (levels - 1));
          }
        }
      }
    }
    // A glyph FreeType cannot load is drawn as nothing, with no advance.
    glyph_bytes += g.coverage.size() + sizeof(Glyph);
    return glyphs.emplace(key, std::move(g)).first->second;
  }

  // Places the glyphs of `text` from x = 0 with kerning; returns the advance width. `placed`
  // gets one entry per code point, `after[k]` the pen x after code point k.
  int Shape(std::u32string_view text, std::vector<Placed>* placed, std::vector<int>* after) {
    placed->clear();
    if (after != nullptr) after->clear();
    const bool kerning = FT_HAS_KERNING(face);
    int pen = 0;
    FT_UInt previous = 0;
    for (char32_t c : text) {
      const Glyph& g = GlyphOf(c);
      if (kerning && previous != 0 && g.index != 0) {
        FT_Vector delta{0, 0};
        if (FT_Get_Kerning(face, previous, g.index, FT_KERNING_DEFAULT, &delta) == 0) {
          pen += static_cast<int>(delta.x >> 6);
        }
      }
      placed->push_back({&g, pen});
      pen += g.advance;
      if (after != nullptr) after->push_back(pen);
      previous = g.index;
    }
    return pen;
  }

  void Draw(Image* image, const std::vector<Placed>& placed, long long x, long long baseline_y,
            const Rgba8& rgba) const {
    for (const Placed& p : placed) {
      const Glyph& g = *p.glyph;
      if (g.coverage.empty()) continue;
      const long long gx = x + p.x + g.left;
      const long long gy = baseline_y - g.top;
      const auto [x0, x1] = Clip(gx, gx + g.width, image->width);
      const auto [y0, y1] = Clip(gy, gy + g.rows, image->height);
      for (int yy = y0; yy < y1; ++yy) {
        const std::uint8_t* row = &g.coverage[static_cast<std::size_t>(yy - gy) * g.width];
        std::uint8_t* out = image->pixel(x0, yy);
        for (int xx = x0; xx < x1; ++xx, out += 4) {
          Blend(out, rgba, (row[xx - gx] * rgba[3] + 127) / 255);
        }
      }
    }
  }
};

struct FontAccess {
  static Font::Impl& Of(Font& font) {
    if (font.impl_ == nullptr) throw std::logic_error("reflex::render::Font: used after a move");
    return *font.impl_;
  }
};

Font::Font(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Font::Font(const std::string& family)
    : impl_(std::make_unique<Impl>(CachedFontData(family, /*is_path=*/false))) {}
Font Font::FromFile(const std::string& path) {
  return Font(std::make_unique<Impl>(CachedFontData(path, /*is_path=*/true)));
}
Font::~Font() = default;
Font::Font(Font&&) noexcept = default;
Font& Font::operator=(Font&&) noexcept = default;

const std::string& Font::file() const {
  if (impl_ == nullptr) throw std::logic_error("reflex::render::Font: used after a move");
  return impl_->data->file;
}
const std::string& Font::family() const {
  if (impl_ == nullptr) throw std::logic_error("reflex::render::Font: used after a move");
  return impl_->family;
}

LineMetrics Font::Metrics(int size_px) {
  Impl& impl = FontAccess::Of(*this);
  impl.SetSize(size_px);
  return impl.Metrics();
}

int Font::TextWidth(std::string_view text, int size_px) {
  Impl& impl = FontAccess::Of(*this);
  const std::u32string decoded = DecodeUtf8(text);
  impl.SetSize(size_px);
  std::vector<Placed> placed;
  return impl.Shape(decoded, &placed, nullptr);
}

int Font::DrawText(Image* image, std::string_view text, int x, int baseline_y, int size_px,
                   const Rgba8& rgba) {
  Impl& impl = FontAccess::Of(*this);
  if (image == nullptr) throw InputError("Font::DrawText: the image is null");
  const std::u32string decoded = DecodeUtf8(text);
  impl.SetSize(size_px);
  std::vector<Placed> placed;
  const int width = impl.Shape(decoded, &placed, nullptr);
  impl.Draw(image, placed, x, baseline_y, rgba);
  return width;
}

// ---- Blocks ------------------------------------------------------------------------------------

namespace {

// Splits `line` into pieces no wider than `limit` (see TextOverflow); at least one piece.
std::vector<std::u32string> FitLine(Font::Impl& impl, const std::u32string& line, int limit,
                                    TextOverflow overflow) {
  std::vector<Placed> placed;
  std::vector<int> after;
  if (impl.Shape(line, &placed, &after) <= limit) return {line};
  std::vector<std::u32string> pieces;
  if (overflow == TextOverflow::kEllipsis) {
    const int ellipsis = impl.GlyphOf(kEllipsis).advance;
    std::size_t keep = 0;  // The longest prefix that fits with the ellipsis after it.
    while (keep < line.size() && after[keep] + ellipsis <= limit) ++keep;
    while (keep > 0 && line[keep - 1] == U' ') --keep;
    pieces.push_back(line.substr(0, keep) + kEllipsis);
    return pieces;
  }
  std::size_t start = 0;
  while (start < line.size()) {
    const int origin = placed[start].x;
    std::size_t end = start;  // Code points [start, end) fit.
    while (end < line.size() && after[end] - origin <= limit) ++end;
    if (end == line.size()) {
      pieces.push_back(line.substr(start));
      break;
    }
    // Break before the last space at or before `end` (the space itself is dropped); a word
    // wider than the whole line is broken where it stops fitting (at least one code point).
    std::size_t cut = end;
    while (cut > start && line[cut] != U' ') --cut;
    if (cut == start) cut = std::max(end, start + 1);
    std::size_t piece_end = cut;
    while (piece_end > start && line[piece_end - 1] == U' ') --piece_end;
    pieces.push_back(line.substr(start, piece_end - start));
    start = cut;
    while (start < line.size() && line[start] == U' ') ++start;
  }
  if (pieces.empty()) pieces.emplace_back();
  return pieces;
}

}  // namespace

TextBlock LayoutTextBlock(Font& font, const std::vector<std::string>& lines, int x, int y,
                          int image_width, const TextBlockStyle& style) {
  Font::Impl& impl = FontAccess::Of(font);
  CheckSize(style.size_px);
  std::vector<std::u32string> decoded;
  decoded.reserve(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    decoded.push_back(DecodeUtf8(lines[i], "text line " + std::to_string(i + 1)));
  }
  TextBlock block;
  block.x = x;
  block.y = y;
  if (lines.empty()) return block;
  impl.SetSize(style.size_px);
  const LineMetrics metrics = impl.Metrics();
  block.padding = style.padding_px >= 0 ? style.padding_px : std::max(2, style.size_px / 3);
  block.line_height = metrics.line_height;
  const long long max_width =
      style.max_width_px > 0 ? style.max_width_px : static_cast<long long>(image_width) - 2LL * x;
  const int limit = static_cast<int>(
      std::clamp<long long>(max_width - 2LL * block.padding, style.size_px, 1LL << 30));
  int widest = 0;
  std::vector<Placed> placed;
  for (const std::u32string& line : decoded) {
    for (const std::u32string& piece : FitLine(impl, line, limit, style.overflow)) {
      widest = std::max(widest, impl.Shape(piece, &placed, nullptr));
      block.lines.push_back(EncodeUtf8(piece));
    }
  }
  const int n = static_cast<int>(block.lines.size());
  block.width = widest + 2 * block.padding;
  block.height =
      2 * block.padding + (n - 1) * metrics.line_height + metrics.ascender + metrics.descender;
  // Saturated: a block placed near the int limits is drawn (clipped away) without overflow.
  block.first_baseline_y = static_cast<int>(std::clamp<long long>(
      static_cast<long long>(y) + block.padding + metrics.ascender, INT_MIN, INT_MAX));
  return block;
}

TextBlock DrawTextBlock(Font& font, const std::vector<std::string>& lines, int x, int y,
                        const TextBlockStyle& style, Image* image) {
  if (image == nullptr) throw InputError("DrawTextBlock: the image is null");
  const TextBlock block = LayoutTextBlock(font, lines, x, y, image->width, style);
  if (block.lines.empty()) return block;
  FillRect(image, block.x, block.y, block.width, block.height, style.box_rgba);
  Font::Impl& impl = FontAccess::Of(font);
  std::vector<Placed> placed;
  for (std::size_t i = 0; i < block.lines.size(); ++i) {
    impl.Shape(DecodeUtf8(block.lines[i]), &placed, nullptr);
    impl.Draw(image, placed, static_cast<long long>(x) + block.padding,
              block.first_baseline_y + static_cast<long long>(i) * block.line_height,
              style.text_rgba);
  }
  return block;
}

}  // namespace reflex::render
