// BVH import: real captures (Bandai Namco, CMU) and small handmade files with known answers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "asset_test_util.hpp"
#include "deixis/anim/fk.hpp"
#include "deixis/asset/bvh_import.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// "Frames: N" as written in the file, read independently of the importer.
long declared_frames(const std::string& text) {
  const size_t at = text.find("Frames:");
  return at == std::string::npos ? -1 : std::stol(text.substr(at + 7, 32));
}

// Angle of a^-1 b from its vector part: precise for small angles, unlike acos of the dot product.
float angle_deg(const glm::quat& a, const glm::quat& b) {
  const glm::quat d = glm::conjugate(glm::normalize(a)) * glm::normalize(b);
  return degrees(2.0f * std::asin(std::min(1.0f, glm::length(glm::vec3(d.x, d.y, d.z)))));
}

TEST(BvhImport, BandaiCapturesHave22JointsSixChannelsAt30Fps) {
  const fs::path dir = test::shared_data("bvh/bandai");
  if (!fs::exists(dir)) GTEST_SKIP() << "absent: " << dir;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".bvh") continue;
    ++files;
    auto data = load_bvh(entry.path().string());
    ASSERT_TRUE(data.ok()) << data.error().message;
    EXPECT_EQ(data->skeleton.size(), 22u) << entry.path();
    EXPECT_EQ(data->channel_count, 22 * 6) << entry.path();
    EXPECT_NEAR(data->motion.frame_rate, 30.0f, 0.01f);
    EXPECT_EQ(long(data->motion.frame_count()), declared_frames(read_all(entry.path())));
    EXPECT_TRUE(data->skeleton.validate().ok());
    EXPECT_TRUE(data->motion.validate(data->skeleton).ok());
    ASSERT_TRUE(data->skeleton.find("Hand_R").has_value());
    // Centimetres to metres: the hips sit about 0.93 m above the root.
    const int hips = *data->skeleton.find("Hips");
    EXPECT_NEAR(data->skeleton.rest_local[hips].translation.y, 0.933f, 0.01f);
  }
  EXPECT_GT(files, 0);
}

TEST(BvhImport, BandaiHipsMovementIsCarriedByTheRootTranslation) {
  const fs::path path = test::shared_data("bvh/bandai/dataset-2_wave-right-hand_normal_001.bvh");
  if (!fs::exists(path)) GTEST_SKIP() << "absent: " << path;
  auto data = load_bvh(path.string());
  ASSERT_TRUE(data.ok()) << data.error().message;
  // Frame 0 of the file: root at 0 with no rotation, Hips position channels (-1.25582, 93.1827,
  // -2.16623) cm. FK must put the hips there.
  const int hips = *data->skeleton.find("Hips");
  const auto model = model_matrices(data->skeleton, data->motion.frame(0));
  const glm::vec3 p = position_of(model[hips]);
  EXPECT_NEAR(p.x, -0.0125582f, 1e-5f);
  EXPECT_NEAR(p.y, 0.931827f, 1e-5f);
  EXPECT_NEAR(p.z, -0.0216623f, 1e-5f);
  BvhImportOptions no_fold;
  no_fold.fold_child_translation = false;
  auto plain = load_bvh(path.string(), no_fold);
  ASSERT_TRUE(plain.ok());
  const auto rest_model = model_matrices(plain->skeleton, plain->motion.frame(0));
  EXPECT_GT(glm::distance(position_of(rest_model[hips]), p), 1e-3f);  // the option makes a difference
}

TEST(BvhImport, CmuFilesLoad) {
  const fs::path dir = fs::path(test::kAssimpModels) / "BVH";
  if (!fs::exists(dir)) GTEST_SKIP() << "absent: " << dir << " (Debian package assimp-testmodels)";
  for (const char* name : {"01_01.bvh", "01_03.bvh", "Boxing_Toes.bvh"}) {
    const fs::path path = dir / name;
    if (!fs::exists(path)) continue;
    const std::string text = read_all(path);
    auto data = load_bvh(path.string());
    ASSERT_TRUE(data.ok()) << data.error().message;
    // Joints: one per ROOT/JOINT keyword (End Sites dropped by default).
    const std::string hierarchy = text.substr(0, text.find("MOTION"));
    const std::regex keyword(R"(\b(ROOT|JOINT)\b)");
    const long joints =
        std::distance(std::sregex_iterator(hierarchy.begin(), hierarchy.end(), keyword), std::sregex_iterator());
    EXPECT_EQ(long(data->skeleton.size()), joints) << name;
    EXPECT_EQ(long(data->motion.frame_count()), declared_frames(text)) << name;
    EXPECT_TRUE(data->motion.validate(data->skeleton).ok()) << name;
  }
  auto cmu = load_bvh((dir / "01_01.bvh").string());
  if (cmu.ok()) {
    EXPECT_NEAR(cmu->motion.frame_rate, 120.0f, 0.1f);
  }
}

// A two-joint file whose rotation values have a known answer.
const char* kSmall = R"(HIERARCHY
ROOT Hips
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Arm
  {
    OFFSET 10 0 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 20 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.04
100 200 300 0 0 0 0 0 0
0 50 0 30 40 50 10 20 30
)";

TEST(BvhImport, EulerChannelsComposeInFileOrder) {
  auto data = parse_bvh(kSmall, "small.bvh");
  ASSERT_TRUE(data.ok()) << data.error().message;
  ASSERT_EQ(data->skeleton.size(), 2u);
  EXPECT_FLOAT_EQ(data->motion.frame_rate, 25.0f);
  const glm::vec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  // Hips: Zrotation Xrotation Yrotation = Rz(30) Rx(40) Ry(50).
  const glm::mat4 hips = glm::rotate(glm::mat4(1), radians(30.f), z) * glm::rotate(glm::mat4(1), radians(40.f), x) *
                         glm::rotate(glm::mat4(1), radians(50.f), y);
  EXPECT_LT(angle_deg(data->motion.frame_rotations(1)[0], glm::quat_cast(glm::mat3(hips))), 0.1f);
  // Arm: Xrotation Yrotation Zrotation = Rx(10) Ry(20) Rz(30), which differs from the other order.
  const glm::mat4 arm = glm::rotate(glm::mat4(1), radians(10.f), x) * glm::rotate(glm::mat4(1), radians(20.f), y) *
                        glm::rotate(glm::mat4(1), radians(30.f), z);
  const glm::mat4 arm_zxy = glm::rotate(glm::mat4(1), radians(30.f), z) * glm::rotate(glm::mat4(1), radians(10.f), x) *
                            glm::rotate(glm::mat4(1), radians(20.f), y);
  EXPECT_LT(angle_deg(data->motion.frame_rotations(1)[1], glm::quat_cast(glm::mat3(arm))), 0.1f);
  EXPECT_GT(angle_deg(data->motion.frame_rotations(1)[1], glm::quat_cast(glm::mat3(arm_zxy))), 1.0f);
  // Centimetres to metres by default; positions of the root are absolute.
  EXPECT_NEAR(data->skeleton.rest_local[1].translation.x, 0.1f, 1e-6f);
  EXPECT_NEAR(data->motion.root_translations[0].x, 1.0f, 1e-6f);
  EXPECT_NEAR(data->motion.root_translations[0].z, 3.0f, 1e-6f);
  EXPECT_NEAR(data->motion.root_translations[1].y, 0.5f, 1e-6f);
}

TEST(BvhImport, UnitScaleAndEndSitesAreOptions) {
  BvhImportOptions options;
  options.scale = 1.0f;
  options.keep_end_sites = true;
  auto data = parse_bvh(kSmall, "small.bvh", options);
  ASSERT_TRUE(data.ok()) << data.error().message;
  ASSERT_EQ(data->skeleton.size(), 3u);
  EXPECT_EQ(data->skeleton.joint_names[2], "Arm_end");
  EXPECT_EQ(data->skeleton.parents[2], 1);
  EXPECT_FLOAT_EQ(data->skeleton.rest_local[2].translation.y, 20.0f);
  EXPECT_FLOAT_EQ(data->skeleton.rest_local[1].translation.x, 10.0f);
  EXPECT_TRUE(data->motion.validate(data->skeleton).ok());
  // The end site has no channels: it keeps the identity rotation.
  EXPECT_FLOAT_EQ(data->motion.frame_rotations(1)[2].w, 1.0f);
}

void expect_error(const std::string& text, const std::string& fragment, int line) {
  auto data = parse_bvh(text, "bad.bvh");
  ASSERT_FALSE(data.ok()) << "parsed: " << text;
  const std::string& message = data.error().message;
  EXPECT_NE(message.find(fragment), std::string::npos) << message;
  EXPECT_EQ(message.rfind(fmt::format("bad.bvh:{}:", line), 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  std::printf("  %s\n", message.c_str());
}

TEST(BvhImport, BrokenFilesNameTheLine) {
  const std::string small = kSmall;
  // Truncated inside the second frame (line 20).
  expect_error(small.substr(0, small.size() - 12), "truncated", 20);
  // Garbage in the first frame (line 19).
  std::string garbage = small;
  garbage.replace(garbage.find("100 200"), 3, "abc");
  expect_error(garbage, "'abc' is not a number", 19);
  // Truncated in the hierarchy.
  expect_error(small.substr(0, small.find("JOINT")), "file ends inside the HIERARCHY", 6);
  // Unknown channel, wrong keyword, missing braces.
  std::string channel = small;
  channel.replace(channel.find("Xrotation Yrotation Zrotation"), 9, "Wrotation");
  expect_error(channel, "unknown channel 'Wrotation'", 9);
  expect_error("HIERARCH\n", "expected 'HIERARCHY'", 1);
  expect_error("HIERARCHY\nROOT a\n{\nOFFSET 0 0\n", "OFFSET needs three numbers", 5);
  // A frame count that the file cannot hold is refused before any allocation.
  std::string huge = small;
  huge.replace(huge.find("Frames: 2"), 9, "Frames: 4000000000");
  expect_error(huge, "truncated", 17);
  std::string bad_time = small;
  bad_time.replace(bad_time.find("0.04"), 4, "-1");
  expect_error(bad_time, "Frame Time", 18);
  expect_error("", "file ends where 'HIERARCHY' was expected", 1);
}

// Every prefix of a valid file fails cleanly (or, cut after the last number, still parses).
TEST(BvhImport, EveryTruncationGivesOneLineOrLoads) {
  const std::string small = kSmall;
  int failures = 0;
  for (size_t keep = 0; keep < small.size(); ++keep) {
    auto data = parse_bvh(small.substr(0, keep), "cut.bvh");
    if (data.ok()) continue;
    ++failures;
    ASSERT_EQ(data.error().message.rfind("cut.bvh:", 0), 0u) << data.error().message;
    ASSERT_EQ(data.error().message.find('\n'), std::string::npos) << data.error().message;
  }
  EXPECT_GT(failures, int(small.size()) - 5);
}

TEST(BvhImport, MissingFileIsAnError) {
  auto data = load_bvh("/nonexistent/walk.bvh");
  ASSERT_FALSE(data.ok());
  EXPECT_NE(data.error().message.find("/nonexistent/walk.bvh: no such file"), std::string::npos);
}

}  // namespace
}  // namespace dx
