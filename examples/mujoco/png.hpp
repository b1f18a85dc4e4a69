// PNG files through libpng's simplified API (Debian: libpng-dev): 8-bit RGB images, top row first.
// encode_png gives the bytes (write them with codex::write_file_atomically); decode_png reads any
// PNG libpng reads, converted to 8-bit RGB.
#pragma once

#include <codex/atomic_file.hpp>
#include <codex/error.hpp>

#include <png.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace codex::mujoco {

using codex::write_file_atomically;

struct RgbImage {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // width * height * 3, top row first
};

// PNG bytes of an RGB image given top row first (width * height * 3 bytes).
inline std::string encode_png(const std::vector<unsigned char>& rgb, int width, int height) {
  if (width <= 0 || height <= 0 ||
      rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3)
    throw Error("encode_png: image of " + std::to_string(rgb.size()) + " bytes is not " +
                std::to_string(width) + " x " + std::to_string(height) + " RGB");
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  // First the size, then the bytes (libpng's documented two-call use).
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, rgb.data(), 0, nullptr))
    throw Error(std::string("encode_png: libpng: ") + image.message);
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&image, out.data(), &size, 0, rgb.data(), 0, nullptr))
    throw Error(std::string("encode_png: libpng: ") + image.message);
  out.resize(size);
  return out;
}

inline RgbImage decode_png(std::string_view bytes) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()))
    throw Error(std::string("decode_png: libpng: ") + image.message);
  image.format = PNG_FORMAT_RGB;
  RgbImage out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.rgb.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr)) {
    const std::string message = image.message;
    png_image_free(&image);
    throw Error("decode_png: libpng: " + message);
  }
  return out;
}

}  // namespace codex::mujoco
