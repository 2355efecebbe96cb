#pragma once
// Minimal image I/O: PGM (P2/P5) and PNG (gray, gray+alpha, RGB, RGBA, 8/16 bit) reading to
// luminance, PGM and PNG writing. Pictures for people are written as PNG.
#include <cstdint>
#include <string>
#include <vector>

namespace stwp {

/// 8-bit luminance image, row 0 = TOP (file order).
struct GrayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< width*height, row-major
  std::vector<std::uint8_t> alpha;   ///< empty when the file had no alpha channel
};

/// 8-bit RGB image, row 0 = TOP.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3*width*height
  RgbImage() = default;
  RgbImage(int w, int h, std::uint8_t r = 255, std::uint8_t g = 255, std::uint8_t b = 255);
  void Set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b);
};

/// Reads PGM or PNG (by content, not extension). RGB is converted to luminance
/// (0.299 R + 0.587 G + 0.114 B). Throws InputError naming the file for a missing,
/// truncated or non-image file.
GrayImage ReadImage(const std::string& path);
void WritePgm(const GrayImage& image, const std::string& path);
void WritePng(const RgbImage& image, const std::string& path);
void WritePng(const GrayImage& image, const std::string& path);

}  // namespace stwp
