// The render, run and bench render commands, run as a user would (the deixis binary).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "render_test_util.hpp"

namespace dx::render {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) { return test::temp_path("deixis_render_test_", name); }

TEST(RenderCommand, WritesAPngOfTheDefaultScenario) {
  const fs::path out = temp_path("default.png");
  fs::remove(out);
  auto result = run_command(deixis_binary() + " render --size 160x120 --camera side --validation --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  auto image = read_png(out.string());
  ASSERT_TRUE(image) << image.error().message;
  EXPECT_EQ(image->width, 160u);
  EXPECT_EQ(image->height, 120u);
  EXPECT_GT(non_uniform_fraction(*image), 0.3);
}

TEST(RenderCommand, UnknownCameraIsOneClearLine) {
  auto result = run_command(deixis_binary() + " render --camera nope --out " + temp_path("x.png").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.output.find("--camera nope"), std::string::npos) << result.output;
}

TEST(RenderCommand, NoVulkanDriverIsAClearError) {
  auto result = run_command("VK_DRIVER_FILES=/nonexistent/icd.json VK_ICD_FILENAMES=/nonexistent/icd.json " +
                            deixis_binary() + " render --out " + temp_path("nodriver.png").string());
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("deixis: vulkan:"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("/nonexistent/icd.json"), std::string::npos) << result.output;
}

TEST(RenderCommand, MissingShaderIsAClearError) {
  auto result = run_command("DEIXIS_SHADER_DIR=/nonexistent " + deixis_binary() + " render --out " +
                            temp_path("noshader.png").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.output.find("/nonexistent/mesh.vert.spv"), std::string::npos) << result.output;
}

TEST(RenderCommand, BadSizeIsRefused) {
  auto result = run_command(deixis_binary() + " render --size 640 --out " + temp_path("x.png").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.output.find("--size 640"), std::string::npos) << result.output;
}

TEST(BenchRender, PrintsTheJsonKeys) {
  auto result = run_command(deixis_binary() + " bench render --size 160x120 --frames 5 --json");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto json = nlohmann::json::parse(result.output, nullptr, false);
  ASSERT_FALSE(json.is_discarded()) << result.output;
  for (const char* key : {"fps", "frame_ms_median", "frame_ms_p99", "device"}) EXPECT_TRUE(json.contains(key)) << key;
  EXPECT_GT(json["fps"].get<double>(), 0.0);
  EXPECT_LE(json["frame_ms_median"].get<double>(), json["frame_ms_p99"].get<double>());
}

TEST(RunCommand, WithoutADisplayPlaysOffscreenIntoAFolder) {
  const fs::path dir = temp_path("frames");
  fs::remove_all(dir);
  auto result = run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + deixis_binary() +
                            " run --size 160x120 --frames 3 --validation --frames-dir " + dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("no display"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find(dir.string()), std::string::npos) << "names the folder: " << result.output;
  for (const char* name : {"frame_0000.png", "frame_0001.png", "frame_0002.png"}) EXPECT_TRUE(fs::exists(dir / name)) << name;
  EXPECT_FALSE(fs::exists(dir / "frame_0003.png"));
}

TEST(RunCommand, WindowUnderXvfbDrawsResizesAndCloses) {
  if (run_command("command -v xvfb-run").exit_code != 0) GTEST_SKIP() << "xvfb-run not installed";
  const fs::path shot = temp_path("window.png");
  fs::remove(shot);
  // 20 frames; halfway the window is resized to 400x300; the last frame is the screenshot.
  auto result = run_command("xvfb-run -a -s '-screen 0 1024x768x24' " + deixis_binary() +
                            " run --size 320x240 --frames 20 --resize 400x300 --validation --no-vsync --select crate"
                            " --screenshot " + shot.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  auto image = read_png(shot.string());
  ASSERT_TRUE(image) << image.error().message;
  EXPECT_EQ(image->width, 400u) << "the swapchain and target followed the resize";
  EXPECT_EQ(image->height, 300u);
  EXPECT_GT(non_uniform_fraction(*image), 0.3) << "not blank";
}

// Minimise and restore under a window manager (twm: without one, X11 cannot iconify): while
// minimised the viewer skips drawing and waits instead of spinning, then carries on.
TEST(RunCommand, WindowSurvivesMinimiseAndRestore) {
  if (run_command("command -v xvfb-run").exit_code != 0) GTEST_SKIP() << "xvfb-run not installed";
  if (run_command("command -v twm").exit_code != 0) GTEST_SKIP() << "twm not installed (tools/bootstrap.sh installs it)";
  // twm's default asks the user to place each new window, which would leave ours unmapped.
  const fs::path twmrc = temp_path("twmrc");
  std::ofstream(twmrc) << "RandomPlacement\nNoTitle\n";
  const fs::path twm_log = temp_path("twm.log");
  fs::remove(twm_log);
  const fs::path shot = temp_path("minimised.png");
  fs::remove(shot);
  // LC_ALL=C: in a UTF-8 locale twm asks for a font set that needs X font packages ("unable to
  // open fontset"); in the C locale it falls back to "fixed", which Xvfb has built in.
  auto result = run_command("timeout 120 xvfb-run -a -s '-screen 0 1024x768x24' sh -c 'LC_ALL=C twm -f " + twmrc.string() +
                            " >" + twm_log.string() + " 2>&1 & sleep 1; " + deixis_binary() +
                            " run --size 320x240 --frames 12 --minimise --validation --no-vsync --screenshot " + shot.string() +
                            "'");
  std::string twm_output;
  if (std::ifstream in{twm_log}) twm_output.assign(std::istreambuf_iterator<char>(in), {});
  ASSERT_EQ(result.exit_code, 0) << result.output << "\ntwm: " << twm_output;
  EXPECT_NE(result.output.find("minimised for"), std::string::npos) << "the window never reported itself minimised\n"
                                                                     << result.output << "\ntwm: " << twm_output;
  auto image = read_png(shot.string());
  ASSERT_TRUE(image) << image.error().message;
  EXPECT_GT(non_uniform_fraction(*image), 0.3) << "not blank after restoring";
}

}  // namespace
}  // namespace dx::render
