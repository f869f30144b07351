#include "render/image_diff.h"

#include <algorithm>
#include <cstdlib>

namespace reflex::render {

ImageComparison CompareImages(const Image& actual, const Image& expected,
                              const ImageTolerance& tolerance) {
  ImageComparison result;
  result.same_size = actual.width == expected.width && actual.height == expected.height &&
                     actual.rgba.size() == expected.rgba.size();
  if (!result.same_size || expected.rgba.empty()) return result;
  result.max_difference = 0;
  const size_t pixels = expected.rgba.size() / 4;
  for (size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (int c = 0; c < 4; ++c) {
      worst = std::max(worst, std::abs(actual.rgba[i * 4 + c] - expected.rgba[i * 4 + c]));
    }
    result.max_difference = std::max(result.max_difference, worst);
    if (worst > tolerance.max_channel_difference) ++result.differing_pixels;
  }
  result.differing_fraction = static_cast<double>(result.differing_pixels) / pixels;
  result.matches = result.differing_fraction <= tolerance.max_differing_fraction;
  return result;
}

Image MakeDiffImage(const Image& actual, const Image& expected, int max_channel_difference) {
  Image diff(expected.width, expected.height);
  const bool same_size = actual.width == expected.width && actual.height == expected.height;
  for (int y = 0; y < expected.height; ++y) {
    for (int x = 0; x < expected.width; ++x) {
      std::uint8_t* out = diff.pixel(x, y);
      const std::uint8_t* e = expected.pixel(x, y);
      int worst = 255;
      if (same_size) {
        const std::uint8_t* a = actual.pixel(x, y);
        worst = 0;
        for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(a[c] - e[c]));
      }
      if (worst > max_channel_difference) {
        out[0] = static_cast<std::uint8_t>(std::min(255, 128 + worst));
        out[1] = 0;
        out[2] = 0;
      } else {
        const int grey = (e[0] + e[1] + e[2]) / 3;
        const auto faded = static_cast<std::uint8_t>(160 + grey * 95 / 255);
        out[0] = out[1] = out[2] = faded;
      }
      out[3] = 255;
    }
  }
  return diff;
}

}  // namespace reflex::render
