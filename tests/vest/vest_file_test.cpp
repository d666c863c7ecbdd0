// The vest file's strict loader.
#include <gtest/gtest.h>

#include "deixis/vest/vest_file.hpp"

namespace {

using namespace dx::vest;

std::string error_of(const std::string& json) {
  auto vest = parse_vest(json, "v.json");
  return vest ? std::string("(no error)") : vest.error().message;
}

TEST(VestFile, ParsesThePapersRig) {
  auto vest = parse_vest(R"({"name": "paper", "heading": "north", "countdown_s": 2.5, "calibration_window_s": 1.25,
    "sites": [{"site": "spine", "frame": "miniahrs"}, {"site": "head", "channel": "unit1", "device": "threespace"},
              {"site": "right_upper_arm"}, {"site": "right_forearm"}, {"site": "grip", "role": "rightHand"}],
    "glove": {"channel": "right_glove"}})", "v.json");
  ASSERT_TRUE(vest) << vest.error().message;
  ASSERT_EQ(vest->sites.size(), 5u);
  EXPECT_EQ(vest->sites[0].role, "spine");
  EXPECT_EQ(vest->sites[0].frame, "miniahrs");
  EXPECT_EQ(vest->sites[1].channel, "unit1");
  EXPECT_EQ(vest->sites[1].device, "threespace");
  EXPECT_EQ(vest->sites[3].role, "rightLowerArm");
  EXPECT_EQ(vest->sites[3].channel, "right_forearm");  // the site's name by default
  EXPECT_EQ(vest->sites[4].role, "rightHand");
  EXPECT_EQ(vest->heading, HeadingMode::North);
  EXPECT_DOUBLE_EQ(vest->countdown_s, 2.5);
  EXPECT_DOUBLE_EQ(vest->calibration_window_s, 1.25);
  ASSERT_TRUE(vest->glove.has_value());
  EXPECT_EQ(vest->glove->channel, "right_glove");
}

TEST(VestFile, RoleNamedSitesAndDefaults) {
  auto vest = parse_vest(R"({"sites": [{"site": "leftUpperArm"}, {"site": "pelvis"}]})", "v.json");
  ASSERT_TRUE(vest) << vest.error().message;
  EXPECT_EQ(vest->sites[0].role, "leftUpperArm");
  EXPECT_EQ(vest->sites[1].role, "hips");
  EXPECT_EQ(vest->heading, HeadingMode::Sensor);
  EXPECT_EQ(vest->heading_site, "leftUpperArm");  // the first site unless told
  EXPECT_DOUBLE_EQ(vest->countdown_s, 3.0);
  EXPECT_DOUBLE_EQ(vest->calibration_window_s, 0.5);
}

TEST(VestFile, UnknownKeysNameTheirJsonPath) {
  EXPECT_EQ(error_of(R"({"sites": [{"site": "head", "chanel": "x"}]})"),
            "v.json: /sites/0/chanel: unknown key (known: site, role, channel, device, frame)");
  EXPECT_EQ(error_of(R"({"sites": [{"site": "head"}], "colour": 1})"),
            "v.json: /colour: unknown key (known: name, sites, heading, heading_site, countdown_s, calibration_window_s, glove)");
  EXPECT_NE(error_of(R"({"sites": [{"site": "head"}], "glove": {"chan": "g"}})").find("/glove/chan: unknown key"), std::string::npos);
}

TEST(VestFile, BadSitesAreRefused) {
  EXPECT_NE(error_of(R"({"sites": [{"site": "tail"}]})").find("/sites/0/site: 'tail' is not a known site"), std::string::npos);
  EXPECT_NE(error_of(R"({"sites": [{"site": "x", "role": "wing"}]})").find("/sites/0/role: 'wing' is not a humanoid role"), std::string::npos);
  EXPECT_NE(error_of(R"({"sites": [{"site": "head"}, {"site": "head"}]})").find("/sites/1/site: 'head' given twice"), std::string::npos);
  EXPECT_NE(error_of(R"({"sites": [{"site": "head"}, {"site": "h2", "role": "head"}]})").find("role 'head' is fed by two sites"), std::string::npos);
  EXPECT_NE(error_of(R"({"sites": [{"site": "head", "frame": "zup"}]})").find("/sites/0/frame: unknown sensor frame 'zup'"), std::string::npos);
  EXPECT_NE(error_of(R"({"sites": []})").find("/sites: expected a non-empty array"), std::string::npos);
  EXPECT_NE(error_of(R"({"sites": [{"site": "head"}], "heading": "west"})").find("/heading: 'west' is not north"), std::string::npos);
  EXPECT_NE(error_of(R"({"sites": [{"site": "head"}], "heading_site": "spine"})").find("/heading_site: 'spine' is not one of the sites"), std::string::npos);
  EXPECT_NE(error_of(R"({"sites": [{"site": "head"}], "countdown_s": -1})").find("/countdown_s"), std::string::npos);
  EXPECT_EQ(error_of(R"({"sites": [{"site": "head"}], "calibration_window_s": "half"})"),
            "v.json: /calibration_window_s: expected a number of seconds in 0..60");
  EXPECT_EQ(error_of("{not json"), "v.json: not valid JSON");
}

TEST(VestFile, MissingFileIsNamed) {
  auto vest = load_vest("/nonexistent/vest.json");
  ASSERT_FALSE(vest);
  EXPECT_EQ(vest.error().message, "/nonexistent/vest.json: cannot open vest file");
}

TEST(VestFile, TheShippedDefaultVestLoads) {
  auto vest = load_vest(std::string(DEIXIS_SOURCE_DIR) + "/content/vests/paper.json");
  ASSERT_TRUE(vest) << vest.error().message;
  EXPECT_EQ(vest->sites.size(), 5u);
}

}  // namespace
