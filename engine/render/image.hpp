#pragma once
// RGBA8 images: PNG files (stb) and the tolerant comparison used by golden-image tests.
#include <cstdint>
#include <string>
#include <vector>

#include "deixis/core/error.hpp"

namespace dx::render {

struct RgbaImage {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint8_t> pixels;  // row-major, top row first, 4 bytes per pixel
};

Status write_png(const std::string& path, const RgbaImage& image);
Result<RgbaImage> read_png(const std::string& path);

struct ImageDiff {
  size_t differing = 0;   // pixels where some channel differs by more than the threshold
  size_t total = 0;
  int max_delta = 0;      // largest channel difference anywhere
  RgbaImage visual;       // differing pixels red over a dimmed copy of `expected`
  double fraction() const { return total ? double(differing) / double(total) : 0.0; }
};

// Compares two images of the same size (fails otherwise) channel by channel.
Result<ImageDiff> compare_images(const RgbaImage& actual, const RgbaImage& expected, int threshold = 5);

// Fraction of pixels that differ from the top-left pixel by more than `threshold`: a cheap
// "not blank" check for screenshots.
double non_uniform_fraction(const RgbaImage& image, int threshold = 8);

}  // namespace dx::render
