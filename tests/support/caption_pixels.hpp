#pragma once
// Caption text in a rendered frame (render::draw_caption: white text at the bottom of the
// view): the near-white pixels of the bottom quarter. Shared by the tests of `render sequence`
// and `run --sequence`, which compare a frame with a caption to one without.
#include <cstddef>
#include <string>

#include "deixis/render/image.hpp"

namespace dx::test {

inline size_t white_caption_pixels(const std::string& png) {
  auto image = render::read_png(png);
  if (!image) return 0;
  size_t white = 0;
  for (uint32_t y = image->height * 3 / 4; y < image->height; ++y)
    for (uint32_t x = 0; x < image->width; ++x) {
      const uint8_t* p = &image->pixels[4 * (size_t(y) * image->width + x)];
      white += p[0] > 235 && p[1] > 235 && p[2] > 235;
    }
  return white;
}

}  // namespace dx::test
