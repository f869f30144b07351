#pragma once

/// @file
/// Tolerant image comparison for snapshot tests: how many pixels differ by more than a
/// per-channel threshold, and a visual diff image.

#include "render/image.h"

namespace reflex::render {

/// A tolerance: a pixel "differs" when any of its R, G, B, A differs by more than
/// `max_channel_difference`; images match when at most `max_differing_fraction` of the pixels
/// differ.
struct ImageTolerance {
  int max_channel_difference = 0;
  double max_differing_fraction = 0.0;
};

/// The outcome of CompareImages.
struct ImageComparison {
  bool same_size = false;
  int differing_pixels = 0;  ///< Pixels beyond the per-channel threshold.
  double differing_fraction = 1.0;
  int max_difference = 255;  ///< Largest channel difference over the image.
  bool matches = false;      ///< same_size and differing_fraction <= max_differing_fraction.
};

/// Compares `actual` with `expected` under `tolerance`.
ImageComparison CompareImages(const Image& actual, const Image& expected,
                              const ImageTolerance& tolerance);

/// A diff image the size of `expected`: pixels within the threshold are a faded grey copy of
/// `expected`, differing pixels are red (brighter for larger differences). Images of different
/// sizes give an all-red image.
Image MakeDiffImage(const Image& actual, const Image& expected, int max_channel_difference);

}  // namespace reflex::render
