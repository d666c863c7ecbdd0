#include <gtest/gtest.h>

#include <filesystem>

#include "deixis/render/image.hpp"

namespace dx::render {
namespace {

RgbaImage solid(uint32_t w, uint32_t h, uint8_t value) {
  RgbaImage image{w, h, std::vector<uint8_t>(size_t(w) * h * 4, value)};
  for (size_t i = 3; i < image.pixels.size(); i += 4) image.pixels[i] = 255;
  return image;
}

TEST(CompareImages, CountsOnlyPixelsBeyondTheThreshold) {
  RgbaImage a = solid(10, 10, 100), b = solid(10, 10, 100);
  b.pixels[0] = 105;       // within 5
  b.pixels[4 * 7 + 1] = 106;  // beyond
  auto diff = compare_images(a, b, 5);
  ASSERT_TRUE(diff);
  EXPECT_EQ(diff->differing, 1u);
  EXPECT_EQ(diff->max_delta, 6);
  EXPECT_DOUBLE_EQ(diff->fraction(), 0.01);
  EXPECT_EQ(diff->visual.pixels[4 * 7], 255);  // marked red
}

TEST(CompareImages, RefusesDifferentSizes) {
  auto diff = compare_images(solid(4, 4, 0), solid(4, 5, 0));
  ASSERT_FALSE(diff);
  EXPECT_NE(diff.error().message.find("4x5"), std::string::npos);
}

TEST(Png, RoundTripsPixels) {
  RgbaImage image = solid(3, 2, 0);
  image.pixels[4] = 200;
  const std::string path = (std::filesystem::temp_directory_path() / "deixis_png_roundtrip.png").string();
  ASSERT_TRUE(write_png(path, image).ok());
  auto back = read_png(path);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->width, 3u);
  EXPECT_EQ(back->pixels, image.pixels);
  std::filesystem::remove(path);
}

TEST(Png, UnwritableFolderIsAnError) {
  Status status = write_png("/nonexistent-folder/x.png", solid(1, 1, 0));
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("/nonexistent-folder/x.png"), std::string::npos);
}

TEST(NonUniform, BlankImageIsUniform) {
  RgbaImage image = solid(8, 8, 50);
  EXPECT_EQ(non_uniform_fraction(image), 0.0);
  for (size_t i = 0; i < 32; ++i) image.pixels[(32 + i) * 4] = 200;
  EXPECT_DOUBLE_EQ(non_uniform_fraction(image), 0.5);
}

}  // namespace
}  // namespace dx::render
