#include "deixis/render/image.hpp"

#include <algorithm>
#include <cstdlib>

// Debian's libstb.so holds the stb implementations; only the declarations are needed here.
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

namespace dx::render {

Status write_png(const std::string& path, const RgbaImage& image) {
  if (image.width == 0 || image.height == 0 || image.pixels.size() != size_t(image.width) * image.height * 4)
    return make_error("{}: refusing to write an empty or inconsistent image", path);
  if (!stbi_write_png(path.c_str(), int(image.width), int(image.height), 4, image.pixels.data(), int(image.width * 4)))
    return make_error("{}: cannot write PNG (does the folder exist and is it writable?)", path);
  return {};
}

Result<RgbaImage> read_png(const std::string& path) {
  int width = 0, height = 0, channels = 0;
  stbi_uc* data = stbi_load(path.c_str(), &width, &height, &channels, 4);
  if (!data) return make_error("{}: cannot read image: {}", path, stbi_failure_reason() ? stbi_failure_reason() : "unknown");
  RgbaImage image;
  image.width = uint32_t(width);
  image.height = uint32_t(height);
  image.pixels.assign(data, data + size_t(width) * height * 4);
  stbi_image_free(data);
  return image;
}

Result<ImageDiff> compare_images(const RgbaImage& actual, const RgbaImage& expected, int threshold) {
  if (actual.width != expected.width || actual.height != expected.height)
    return make_error("image sizes differ: {}x{} vs expected {}x{}", actual.width, actual.height, expected.width,
                      expected.height);
  ImageDiff diff;
  diff.total = size_t(actual.width) * actual.height;
  diff.visual = expected;
  for (size_t i = 0; i < diff.total; ++i) {
    int delta = 0;
    for (int c = 0; c < 4; ++c) delta = std::max(delta, std::abs(int(actual.pixels[i * 4 + c]) - int(expected.pixels[i * 4 + c])));
    diff.max_delta = std::max(diff.max_delta, delta);
    uint8_t* out = &diff.visual.pixels[i * 4];
    if (delta > threshold) {
      ++diff.differing;
      out[0] = 255, out[1] = 0, out[2] = 0, out[3] = 255;
    } else {
      for (int c = 0; c < 3; ++c) out[c] = uint8_t(out[c] / 3);
      out[3] = 255;
    }
  }
  return diff;
}

double non_uniform_fraction(const RgbaImage& image, int threshold) {
  const size_t total = size_t(image.width) * image.height;
  if (total == 0) return 0.0;
  size_t different = 0;
  for (size_t i = 0; i < total; ++i) {
    int delta = 0;
    for (int c = 0; c < 3; ++c) delta = std::max(delta, std::abs(int(image.pixels[i * 4 + c]) - int(image.pixels[c])));
    if (delta > threshold) ++different;
  }
  return double(different) / double(total);
}

}  // namespace dx::render
