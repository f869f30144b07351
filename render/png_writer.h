#pragma once

/// @file
/// PNG files through libpng: WritePng (atomic: a temporary file in the same folder, then a
/// rename) and ReadPng (for tests and tools).

#include <string>

#include "render/image.h"

namespace reflex::render {

/// Writes `image` as an 8-bit RGBA PNG at `path`. The bytes depend only on the image (fixed
/// compression settings, no time stamp). The file is first written as `<path>.tmp-<pid>` and
/// then renamed over `path`, so readers never see a partial file.
/// @throws reflex::InputError if the image is empty or its buffer size does not match.
/// @throws std::runtime_error naming the path if the file cannot be created, written or renamed
/// (for example an unwritable or missing folder).
void WritePng(const std::string& path, const Image& image);

/// Reads a PNG file (any bit depth and colour type) and converts it to RGBA8.
/// @throws std::runtime_error naming the path if the file cannot be opened or is not a PNG.
Image ReadPng(const std::string& path);

}  // namespace reflex::render
