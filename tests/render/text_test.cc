// Unit tests of render/text.h: the font found through fontconfig, UTF-8 decoding, glyph drawing
// (coverage, anti-aliasing, blending, clipping), block layout (wrapping, ellipsis, the box) and
// determinism.

#include "render/text.h"

#include <algorithm>
#include <climits>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "ik/errors.h"

namespace reflex::render {
namespace {

constexpr Rgba8 kWhite = {255, 255, 255, 255};

Font& SharedFont() {
  static Font font;
  return font;
}

// An opaque image of one colour.
Image Filled(int w, int h, const Rgba8& rgba) {
  Image image(w, h);
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    for (int c = 0; c < 4; ++c) image.rgba[i + c] = rgba[c];
  }
  return image;
}

// Pixels whose red channel differs from `background_red`; their bounding box.
struct Ink {
  int pixels = 0;
  int partial = 0;  // Neither background nor full text colour: anti-aliased edge pixels.
  int x0 = INT_MAX, y0 = INT_MAX, x1 = INT_MIN, y1 = INT_MIN;
};

Ink InkOf(const Image& image, int background_red, int text_red) {
  Ink ink;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const int r = image.pixel(x, y)[0];
      if (r == background_red) continue;
      ++ink.pixels;
      if (r != text_red) ++ink.partial;
      ink.x0 = std::min(ink.x0, x);
      ink.y0 = std::min(ink.y0, y);
      ink.x1 = std::max(ink.x1, x);
      ink.y1 = std::max(ink.y1, y);
    }
  }
  return ink;
}

std::vector<std::string> Words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

TEST(FontTest, FindsDejaVuSansThroughFontconfig) {
  Font& font = SharedFont();
  EXPECT_EQ(font.family(), "DejaVu Sans");
  EXPECT_NE(font.file().find("DejaVuSans"), std::string::npos) << font.file();
  // A second Font shares the bytes read once per process: same file.
  Font again;
  EXPECT_EQ(again.file(), font.file());
}

TEST(FontTest, MissingFamilyOrFileSaysWhatToInstall) {
  try {
    Font font("Reflex No Such Family");
    FAIL() << "a font of a family that does not exist was loaded: " << font.file();
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'Reflex No Such Family'"), std::string::npos) << message;
    EXPECT_NE(message.find("fonts-dejavu-core"), std::string::npos) << message;
  }
  const std::string missing = std::string(REFLEX_TEST_OUT_DIR) + "/no_such_font.ttf";
  try {
    Font::FromFile(missing);
    FAIL() << "a missing font file was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string not_font = std::string(REFLEX_TEST_OUT_DIR) + "/not_a_font.ttf";
  std::FILE* file = std::fopen(not_font.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  std::fputs("this is not a font\n", file);
  std::fclose(file);
  try {
    Font::FromFile(not_font);
    FAIL() << "a text file was loaded as a font";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a font"), std::string::npos) << e.what();
  }
  std::remove(not_font.c_str());
}

TEST(FontTest, MetricsScaleWithSize) {
  const LineMetrics m18 = SharedFont().Metrics(18);
  // DejaVu Sans: ascender 0.928 em, descender 0.236 em, line height 1.164 em (its hhea table),
  // each rounded up to whole pixels: 17, 5 and 21 at 18 px; allow 1 px for rounding.
  EXPECT_NEAR(m18.ascender, 17, 1);
  EXPECT_NEAR(m18.descender, 5, 1);
  EXPECT_NEAR(m18.line_height, 21, 1);
  const LineMetrics m36 = SharedFont().Metrics(36);
  EXPECT_NEAR(m36.line_height, 2 * m18.line_height, 2);
  EXPECT_THROW(SharedFont().Metrics(0), InputError);
  EXPECT_THROW(SharedFont().Metrics(kMaxTextSizePx + 1), InputError);
}

TEST(Utf8Test, DecodesOneToFourByteSequences) {
  EXPECT_EQ(DecodeUtf8("a"), U"a");
  EXPECT_EQ(DecodeUtf8("\xCE\xB1"), U"\u03B1");                // α
  EXPECT_EQ(DecodeUtf8("\xE2\x89\xA5 5000"), U"\u2265 5000");  // ≥
  EXPECT_EQ(DecodeUtf8("45\xC2\xB0"), U"45\u00B0");            // °
  EXPECT_EQ(DecodeUtf8("\xF0\x9F\x98\x80"), U"\U0001F600");
  EXPECT_EQ(DecodeUtf8(""), U"");
}

TEST(Utf8Test, InvalidInputNamesTheByte) {
  struct Case {
    std::string text;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"ab\xFF", "at byte 2 (0xFF"},          // Never in UTF-8.
      {"\x80", "at byte 0 (0x80"},            // Continuation without a lead.
      {"x\xC3", "at byte 1 (0xC3"},           // Cut short by the end.
      {"\xC3(", "cut short by the next"},     // Cut short by ASCII.
      {"\xC0\xAF", "at byte 0 (0xC0"},        // Overlong '/' (0xC0 never occurs).
      {"\xE0\x80\xAF", "overlong"},           // Overlong '/', three bytes.
      {"\xED\xA0\x80", "surrogate"},          // U+D800.
      {"\xF4\x90\x80\x80", "above U+10FFFF"}  // U+110000.
  };
  for (const Case& c : cases) {
    try {
      DecodeUtf8(c.text, "caption");
      ADD_FAILURE() << "accepted invalid UTF-8 expecting '" << c.says << "'";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind("caption: not valid UTF-8", 0), 0u) << message;
      EXPECT_NE(message.find(c.says), std::string::npos) << message;
    }
  }
  EXPECT_THROW(SharedFont().TextWidth("\xFF", 18), InputError);
}

TEST(TextTest, GreekAndSymbolsHaveRealAntiAliasedGlyphs) {
  // Each character drawn alone on black: some ink, some of it anti-aliased, and not the
  // missing-glyph box (U+10FFFD is a private-use code point that DejaVu Sans has no glyph for).
  auto draw = [](const std::string& text) {
    Image image = Filled(40, 40, {0, 0, 0, 255});
    SharedFont().DrawText(&image, text, 8, 30, 24, kWhite);
    return image;
  };
  const Image missing = draw("\xF4\x8F\xBF\xBD");
  for (const std::string text : {"\xCE\xB1", "\xE2\x89\xA5", "\xC2\xB0", "\xC2\xB5", "m"}) {
    const Image image = draw(text);
    const Ink ink = InkOf(image, 0, 255);
    EXPECT_GT(ink.pixels, 10) << text;
    EXPECT_GT(ink.partial, 0) << text << " is not anti-aliased";
    EXPECT_NE(image.rgba, missing.rgba) << text << " is drawn as the missing-glyph box";
  }
  EXPECT_NE(draw("\xCE\xB1").rgba, draw("a").rgba);  // α is not a Latin a.
}

TEST(TextTest, WidthGrowsWithTextAndSize) {
  Font& font = SharedFont();
  EXPECT_EQ(font.TextWidth("", 18), 0);
  const int one = font.TextWidth("m", 18);
  EXPECT_GT(one, 0);
  EXPECT_GT(font.TextWidth("mm", 18), one);
  EXPECT_GT(font.TextWidth("mmm", 18), font.TextWidth("mm", 18));
  EXPECT_GT(font.TextWidth("m/m_max 0.91", 18), font.TextWidth("m/m_max", 18));
  // Whole-pixel advances at each size: twice the size is twice the width within a pixel a glyph.
  const std::string text = "Reflex alpha";
  EXPECT_NEAR(font.TextWidth(text, 36), 2 * font.TextWidth(text, 18),
              static_cast<double>(text.size()));
}

TEST(TextTest, InkLiesAroundTheBaselineWithinTheAdvance) {
  Font& font = SharedFont();
  Image image = Filled(200, 60, {0, 0, 0, 255});
  const int width = font.DrawText(&image, "Hg m/m_max", 10, 40, 18, kWhite);
  EXPECT_EQ(width, font.TextWidth("Hg m/m_max", 18));
  const LineMetrics m = font.Metrics(18);
  const Ink ink = InkOf(image, 0, 255);
  EXPECT_GE(ink.x0, 10);
  EXPECT_LE(ink.x1, 10 + width);
  EXPECT_GE(ink.y0, 40 - m.ascender);
  EXPECT_LE(ink.y1, 40 + m.descender);
  // 'H' reaches the cap height (about 0.73 em = 13 px above the baseline), 'g' descends.
  EXPECT_LE(ink.y0, 40 - 12);
  EXPECT_GE(ink.y1, 40 + 2);
}

TEST(TextTest, CoverageIsBlendedWithTheTextAlpha) {
  Image image = Filled(60, 40, {0, 0, 0, 255});
  SharedFont().DrawText(&image, "H", 10, 30, 24, {255, 255, 255, 128});
  int brightest = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x)
      brightest = std::max<int>(brightest, image.pixel(x, y)[0]);
  }
  // Full coverage of white at alpha 128 over black: 128 exactly ((255 * 128 + 127) / 255).
  EXPECT_EQ(brightest, 128);
  EXPECT_EQ(image.pixel(30, 10)[3], 255);  // Alpha of an opaque image stays opaque.
}

TEST(TextTest, ClippingAtEveryEdgeMatchesACropOfTheWholeText) {
  // Drawn at a position where it crosses an edge, the text must give exactly the pixels of the
  // same text drawn inside a larger image, cropped; the buffer keeps its size. (An out-of-bounds
  // write would also be caught by the AddressSanitizer build, which runs this test.)
  Font& font = SharedFont();
  const std::string text = "\xCE\xB1 \xE2\x89\xA5 5000, 45\xC2\xB0 Wg";
  Image big = Filled(300, 120, {40, 80, 120, 255});
  font.DrawText(&big, text, 100, 60, 20, kWhite);
  const int w = 60, h = 30;
  for (const auto& [ox, oy] : std::vector<std::pair<int, int>>{
           {90, 40}, {150, 40}, {120, 30}, {120, 55}, {95, 35}, {200, 50}}) {
    Image small = Filled(w, h, {40, 80, 120, 255});
    font.DrawText(&small, text, 100 - ox, 60 - oy, 20, kWhite);
    ASSERT_EQ(small.rgba.size(), static_cast<std::size_t>(w) * h * 4);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        for (int c = 0; c < 4; ++c) {
          ASSERT_EQ(small.pixel(x, y)[c], big.pixel(ox + x, oy + y)[c])
              << "window (" << ox << ", " << oy << ") pixel (" << x << ", " << y << ")";
        }
      }
    }
  }
  // Far outside (including positions near the int limits): nothing changes.
  Image tiny = Filled(8, 8, {1, 2, 3, 255});
  const Image before = tiny;
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{-1000, 4},
                                                             {1000, 4},
                                                             {0, -1000},
                                                             {0, 1000},
                                                             {INT_MAX, INT_MAX},
                                                             {INT_MIN, INT_MIN},
                                                             {INT_MAX - 5, 4},
                                                             {4, INT_MIN + 5}}) {
    font.DrawText(&tiny, text, x, y, 20, kWhite);
    DrawTextBlock(font, {text}, x, y, {}, &tiny);
  }
  EXPECT_EQ(tiny.rgba, before.rgba);
  EXPECT_THROW(font.DrawText(nullptr, "x", 0, 0, 18, kWhite), InputError);
}

TEST(TextBlockTest, BoxIsTranslucentAndTextIsInsideIt) {
  Font& font = SharedFont();
  const Rgba8 background = {200, 210, 220, 255};
  Image image = Filled(320, 120, background);
  TextBlockStyle style;
  const TextBlock block =
      DrawTextBlock(font, {"minimum m/m_max 0.512", "t = 2.50 s"}, 6, 6, style, &image);
  ASSERT_EQ(block.lines.size(), 2u);
  EXPECT_EQ(block.padding, 6);  // 18 / 3.
  const LineMetrics m = font.Metrics(18);
  EXPECT_EQ(block.height, 2 * 6 + m.line_height + m.ascender + m.descender);
  EXPECT_EQ(block.width, font.TextWidth("minimum m/m_max 0.512", 18) + 2 * 6);
  EXPECT_EQ(block.first_baseline_y, 6 + 6 + m.ascender);
  // A box pixel without text: the box colour over the background at alpha 170.
  const std::uint8_t* box = image.pixel(block.x + 1, block.y + 1);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(box[c], (style.box_rgba[c] * 170 + background[c] * 85 + 127) / 255) << c;
  }
  // Outside the box: untouched. Inside: bright text pixels.
  EXPECT_EQ(image.pixel(block.x + block.width, block.y + 2)[0], background[0]);
  EXPECT_EQ(image.pixel(block.x + 2, block.y + block.height)[0], background[0]);
  int bright = 0;
  for (int y = block.y; y < block.y + block.height; ++y) {
    for (int x = block.x; x < block.x + block.width; ++x) bright += image.pixel(x, y)[0] > 240;
  }
  EXPECT_GT(bright, 100);
  // A blank line keeps its place, and no lines is no block.
  EXPECT_EQ(LayoutTextBlock(font, {"a", "", "b"}, 0, 0, 320).lines.size(), 3u);
  const TextBlock empty = LayoutTextBlock(font, {}, 0, 0, 320);
  EXPECT_EQ(empty.width, 0);
  EXPECT_EQ(empty.height, 0);
}

TEST(TextBlockTest, ALineWiderThanTheImageIsWrappedAtSpaces) {
  Font& font = SharedFont();
  const std::string line =
      "paper_s1_obstacle / alpha_5000_with_constraint: minimum distance 0.031 m (t = 2.45 s)";
  const int image_width = 320, x = 6;
  const TextBlock block = LayoutTextBlock(font, {line}, x, x, image_width);
  ASSERT_GT(block.lines.size(), 1u);
  for (const std::string& w : Words(line)) {  // The premise: every word fits on a line.
    ASSERT_LE(font.TextWidth(w, 18), image_width - 2 * x - 2 * block.padding) << w;
  }
  EXPECT_LE(block.x + block.width, image_width - x);
  std::vector<std::string> words;
  for (const std::string& piece : block.lines) {
    EXPECT_LE(font.TextWidth(piece, 18), image_width - 2 * x - 2 * block.padding) << piece;
    EXPECT_FALSE(piece.empty());
    EXPECT_NE(piece.front(), ' ');
    EXPECT_NE(piece.back(), ' ');
    for (const std::string& w : Words(piece)) words.push_back(w);
  }
  EXPECT_EQ(words, Words(line));  // Every word kept, in order, none broken.
  // A word wider than the line is broken inside it, losing nothing.
  const std::string word(60, 'W');
  const TextBlock broken = LayoutTextBlock(font, {word}, 0, 0, 200);
  ASSERT_GT(broken.lines.size(), 1u);
  std::string joined;
  for (const std::string& piece : broken.lines) {
    EXPECT_LE(font.TextWidth(piece, 18), 200 - 2 * broken.padding);
    joined += piece;
  }
  EXPECT_EQ(joined, word);
}

TEST(TextBlockTest, EllipsisCutsALineToTheWidth) {
  Font& font = SharedFont();
  TextBlockStyle style;
  style.overflow = TextOverflow::kEllipsis;
  const std::string line = "paper_s1_obstacle / alpha_5000 \xCE\xB1 \xE2\x89\xA5 5000, long text";
  const TextBlock block = LayoutTextBlock(font, {line, "short"}, 4, 4, 200, style);
  ASSERT_EQ(block.lines.size(), 2u);
  const std::string& cut = block.lines[0];
  const std::string ellipsis = "\xE2\x80\xA6";
  ASSERT_GT(cut.size(), ellipsis.size());
  EXPECT_EQ(cut.substr(cut.size() - ellipsis.size()), ellipsis);
  EXPECT_EQ(line.rfind(cut.substr(0, cut.size() - ellipsis.size()), 0), 0u);  // A prefix.
  EXPECT_LE(font.TextWidth(cut, 18), 200 - 2 * 4 - 2 * block.padding);
  EXPECT_GT(font.TextWidth(cut, 18), 100);  // It uses the room there is.
  EXPECT_EQ(block.lines[1], "short");
}

TEST(TextBlockTest, SameInputGivesIdenticalBytes) {
  const std::vector<std::string> lines = {"paper_s2 / alpha = 90000", "\xCE\xB1 \xE2\x89\xA5 5000"};
  Image a = Filled(320, 240, {100, 120, 140, 255});
  Image b = a;
  Image c = a;
  DrawTextBlock(SharedFont(), lines, 5, 5, {}, &a);
  DrawTextBlock(SharedFont(), lines, 5, 5, {}, &b);
  Font fresh;
  DrawTextBlock(fresh, lines, 5, 5, {}, &c);
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_EQ(a.rgba, c.rgba);
}

// The suite renders from one thread per core, each with its own Renderer and so its own Font,
// all made at the same moment: the first lookup of the family must happen once, and every
// thread's caption must be the same bytes.
TEST(TextBlockTest, FontsMadeInSeveralThreadsAtOnceDrawTheSameBytes) {
  const std::vector<std::string> lines = {"paper_s1 / \xCE\xB1 = 5000", "t = 1.00 s"};
  constexpr int kThreads = 4;
  std::vector<Image> images(kThreads, Filled(200, 60, {50, 60, 70, 255}));
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&images, &lines, i]() {
      Font font;
      for (int k = 0; k < 20; ++k) DrawTextBlock(font, lines, 4, 4, {}, &images[i]);
    });
  }
  for (std::thread& t : threads) t.join();
  // Drawing 20 times over the same place is not idempotent (the box darkens), so compare with
  // the reference drawn as often, after the threads (each ctest case is its own process, so the
  // threads made the process's first Fonts).
  Image reference = Filled(200, 60, {50, 60, 70, 255});
  for (int k = 0; k < 20; ++k) DrawTextBlock(SharedFont(), lines, 4, 4, {}, &reference);
  for (const Image& image : images) EXPECT_EQ(image.rgba, reference.rgba);
}

TEST(TextBlockTest, InvalidUtf8NamesTheLineAndDrawsNothing) {
  Image image = Filled(200, 80, {9, 9, 9, 255});
  const Image before = image;
  try {
    DrawTextBlock(SharedFont(), {"fine", "bad \xE2\x89"}, 4, 4, {}, &image);
    FAIL() << "invalid UTF-8 was drawn";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("text line 2: not valid UTF-8 at byte 4"), std::string::npos) << message;
  }
  EXPECT_EQ(image.rgba, before.rgba);
  TextBlockStyle bad;
  bad.size_px = 0;
  EXPECT_THROW(DrawTextBlock(SharedFont(), {"x"}, 0, 0, bad, &image), InputError);
  EXPECT_THROW(DrawTextBlock(SharedFont(), {"x"}, 0, 0, {}, nullptr), InputError);
  EXPECT_EQ(image.rgba, before.rgba);
}

TEST(TextBlockTest, CaptionSizeFollowsTheImageHeight) {
  EXPECT_EQ(CaptionSizePx(480), 18);
  EXPECT_EQ(CaptionSizePx(1080), 42);
  EXPECT_EQ(CaptionSizePx(624), 24);
  EXPECT_EQ(CaptionSizePx(338), 13);  // 13.0.
  EXPECT_EQ(CaptionSizePx(240), 13);  // 9.2, raised to the legible minimum.
  EXPECT_EQ(CaptionSizePx(1), 13);
}

}  // namespace
}  // namespace reflex::render
