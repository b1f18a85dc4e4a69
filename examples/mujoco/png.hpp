// A minimal PNG encoder (8-bit RGB, no interlace, zlib from Debian's zlib1g-dev). Files are written
// with codex::write_file_atomically.
#pragma once

#include <codex/atomic_file.hpp>
#include <codex/error.hpp>

#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace codex::mujoco {

using codex::write_file_atomically;

// PNG bytes of an RGB image given top row first (width * height * 3 bytes).
inline std::string encode_png(const std::vector<unsigned char>& rgb, int width, int height) {
  if (width <= 0 || height <= 0 ||
      rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3)
    throw Error("encode_png: image of " + std::to_string(rgb.size()) + " bytes is not " +
                std::to_string(width) + " x " + std::to_string(height) + " RGB");
  std::vector<unsigned char> raw;  // each row: filter type 0, then the pixels
  raw.reserve(static_cast<std::size_t>(height) * (1 + 3 * static_cast<std::size_t>(width)));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    const auto* row =
        rgb.data() + static_cast<std::size_t>(y) * 3 * static_cast<std::size_t>(width);
    raw.insert(raw.end(), row, row + 3 * width);
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<unsigned char> packed(packed_size);
  if (compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw Error("encode_png: zlib compression failed");
  packed.resize(packed_size);

  std::string out("\x89PNG\r\n\x1a\n", 8);
  const auto be32 = [](std::string& s, std::uint32_t v) {
    for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
  };
  const auto chunk = [&](const char* type, const unsigned char* data, std::size_t n) {
    be32(out, static_cast<std::uint32_t>(n));
    std::string body(type, 4);
    body.append(reinterpret_cast<const char*>(data), n);
    out += body;
    be32(out, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()),
                                               static_cast<uInt>(body.size()))));
  };
  std::string header;
  be32(header, static_cast<std::uint32_t>(width));
  be32(header, static_cast<std::uint32_t>(height));
  header += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit, RGB, deflate, filter 0, no interlace
  chunk("IHDR", reinterpret_cast<const unsigned char*>(header.data()), header.size());
  chunk("IDAT", packed.data(), packed.size());
  chunk("IEND", nullptr, 0);
  return out;
}

}  // namespace codex::mujoco
