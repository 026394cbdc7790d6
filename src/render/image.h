#pragma once

/// @file
/// RGB images in memory and as PNG files (libpng): encoding, atomic writing, reading back, and
/// the filmstrip that lays a cell's snapshots side by side.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace adb::render {

/// An 8-bit RGB image, rows top to bottom, pixels left to right.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // (3 width height)

  Image() = default;
  Image(int w, int h, std::uint8_t fill = 0) : width(w), height(h), rgb(3u * w * h, fill) {}
  std::uint8_t* at(int x, int y) { return &rgb[3u * (static_cast<std::size_t>(y) * width + x)]; }
  const std::uint8_t* at(int x, int y) const {
    return &rgb[3u * (static_cast<std::size_t>(y) * width + x)];
  }
};

/// The PNG encoding of `image` (8-bit RGB, no interlacing).
/// @throws std::runtime_error if libpng fails.
std::string EncodePng(const Image& image);

/// Writes `image` as a PNG file, atomically (a temporary file, then a rename).
void WritePng(const std::filesystem::path& path, const Image& image);

/// Reads a PNG file of any bit depth and colour type as 8-bit RGB (alpha dropped, grey expanded).
/// @throws std::runtime_error naming the file if it is missing or not a valid PNG.
Image ReadPng(const std::filesystem::path& path);

/// `image` scaled to `height` rows keeping its aspect ratio (box filter when shrinking,
/// nearest pixel when enlarging).
Image Resize(const Image& image, int height);

/// The frames side by side, each scaled to `height` rows, separated and framed by `gap`
/// pixels of `background` grey.
Image Filmstrip(const std::vector<Image>& frames, int height, int gap = 6,
                std::uint8_t background = 255);

}  // namespace adb::render
