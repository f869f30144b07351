#include "render/png_writer.h"

#include <png.h>
#include <unistd.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "ik/errors.h"

namespace reflex::render {
namespace {

// libpng reports errors through a callback that must not return; it stores the message and
// longjmps back to the setjmp in the caller.
struct ErrorState {
  std::string message;
};

void OnPngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<ErrorState*>(png_get_error_ptr(png));
  if (state != nullptr) state->message = message;
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}

std::string Errno() { return std::strerror(errno); }

// Writes the PNG into an open FILE; returns an error message, empty on success. Kept free of
// C++ objects with destructors between setjmp and longjmp.
std::string WriteToFile(FILE* file, const Image& image, const std::vector<png_bytep>& rows) {
  ErrorState state;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, OnPngError, OnPngWarning);
  if (png == nullptr) return "png_create_write_struct failed";
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return "png_create_info_struct failed";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return state.message.empty() ? std::string("libpng error") : state.message;
  }
  png_init_io(png, file);
  png_set_compression_level(png, 9);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_ALL_FILTERS);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB_ALPHA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return "";
}

std::string ReadFromFile(FILE* file, Image* image) {
  ErrorState state;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, OnPngError, OnPngWarning);
  if (png == nullptr) return "png_create_read_struct failed";
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return "png_create_info_struct failed";
  }
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return state.message.empty() ? std::string("libpng error") : state.message;
  }
  png_init_io(png, file);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info);
  const png_uint_32 height = png_get_image_height(png, info);
  const int color_type = png_get_color_type(png, info);
  const int bit_depth = png_get_bit_depth(png, info);
  if (bit_depth == 16) png_set_strip_16(png);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (color_type == PNG_COLOR_TYPE_GRAY || color_type == PNG_COLOR_TYPE_GRAY_ALPHA) {
    png_set_gray_to_rgb(png);
  }
  if (!(color_type & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS)) {
    png_set_filler(png, 0xff, PNG_FILLER_AFTER);
  }
  png_read_update_info(png, info);
  *image = Image(static_cast<int>(width), static_cast<int>(height));
  rows.resize(height);
  for (png_uint_32 y = 0; y < height; ++y) rows[y] = image->pixel(0, static_cast<int>(y));
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return "";
}

}  // namespace

void WritePng(const std::string& path, const Image& image) {
  if (image.width < 1 || image.height < 1 ||
      image.rgba.size() != static_cast<size_t>(image.width) * image.height * 4) {
    throw InputError("WritePng('" + path + "'): the image is empty or its rgba buffer (" +
                     std::to_string(image.rgba.size()) + " bytes) does not hold " +
                     std::to_string(image.width) + "x" + std::to_string(image.height) +
                     " RGBA pixels");
  }
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) {
    throw std::runtime_error("WritePng: cannot create '" + temporary + "' (for '" + path + "'): " +
                             Errno() + ". Fix: make sure the folder exists and is writable");
  }
  std::vector<png_bytep> rows(static_cast<size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    rows[static_cast<size_t>(y)] = const_cast<png_bytep>(image.pixel(0, y));
  }
  const std::string error = WriteToFile(file, image, rows);
  const bool flushed = std::fflush(file) == 0;
  const bool closed = std::fclose(file) == 0;
  if (!error.empty() || !flushed || !closed) {
    std::remove(temporary.c_str());
    throw std::runtime_error("WritePng: writing '" + temporary + "' (for '" + path +
                             "') failed: " + (error.empty() ? Errno() : error));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = Errno();
    std::remove(temporary.c_str());
    throw std::runtime_error("WritePng: cannot rename '" + temporary + "' to '" + path +
                             "': " + reason);
  }
}

Image ReadPng(const std::string& path) {
  FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    throw std::runtime_error("ReadPng: cannot open '" + path + "': " + Errno());
  }
  unsigned char signature[8] = {0};
  const size_t got = std::fread(signature, 1, sizeof(signature), file);
  if (got != sizeof(signature) || png_sig_cmp(signature, 0, sizeof(signature)) != 0) {
    std::fclose(file);
    throw std::runtime_error("ReadPng: '" + path + "' is not a PNG file");
  }
  std::rewind(file);
  Image image;
  const std::string error = ReadFromFile(file, &image);
  std::fclose(file);
  if (!error.empty()) {
    throw std::runtime_error("ReadPng: cannot decode '" + path + "': " + error);
  }
  return image;
}

}  // namespace reflex::render
