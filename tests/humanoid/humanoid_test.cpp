// Humanoid role mapping: every naming style on synthetic skeletons, the VRM extension, the
// mapping file, and the real files (trainer, RobotExpressive, Bandai and CMU BVH).
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include <gtest/gtest.h>

#include "deixis/anim/humanoid.hpp"
#include "deixis/asset/bvh_import.hpp"
#include "deixis/asset/gltf_import.hpp"

namespace {

namespace fs = std::filesystem;
using dx::HumanoidMapping;
using dx::HumanoidOptions;
using dx::Skeleton;

// The standard humanoid hierarchy, one entry per role: role, parent role.
const std::vector<std::pair<std::string, std::string>>& standard_hierarchy() {
  static const std::vector<std::pair<std::string, std::string>> h = [] {
    std::vector<std::pair<std::string, std::string>> v = {
        {"hips", ""}, {"spine", "hips"}, {"chest", "spine"}, {"upperChest", "chest"},
        {"neck", "upperChest"}, {"head", "neck"}};
    for (std::string side : {"left", "right"}) {
      auto r = [&](const std::string& s) { return side + s; };
      v.push_back({r("Shoulder"), "upperChest"});
      v.push_back({r("UpperArm"), r("Shoulder")});
      v.push_back({r("LowerArm"), r("UpperArm")});
      v.push_back({r("Hand"), r("LowerArm")});
      const char* fingers[] = {"Thumb", "Index", "Middle", "Ring", "Little"};
      for (std::string f : fingers) {
        const std::vector<std::string> segs = f == "Thumb" ? std::vector<std::string>{"Metacarpal", "Proximal", "Distal"}
                                                           : std::vector<std::string>{"Proximal", "Intermediate", "Distal"};
        std::string parent = r("Hand");
        for (const auto& s : segs) {
          v.push_back({r(f + s), parent});
          parent = r(f + s);
        }
      }
      v.push_back({r("UpperLeg"), "hips"});
      v.push_back({r("LowerLeg"), r("UpperLeg")});
      v.push_back({r("Foot"), r("LowerLeg")});
      v.push_back({r("Toes"), r("Foot")});
    }
    return v;
  }();
  return h;
}

// Builds the standard hierarchy with the names a rig style gives each role; roles the style
// names "" are left out (their children hang off the nearest named ancestor). Extra joints
// (end sites, helpers) are appended as children of the named roles.
struct Styled {
  Skeleton skeleton;
  std::map<std::string, std::string> expected;  // role -> joint name
};

Styled build_style(const std::function<std::string(const std::string& role)>& name_of,
                   const std::vector<std::pair<std::string, std::string>>& extras = {}) {
  Styled out;
  std::map<std::string, int> index_of_role;
  for (const auto& [role, parent_role] : standard_hierarchy()) {
    std::string pr = parent_role;
    // Climb to the nearest ancestor the style names.
    while (!pr.empty() && !index_of_role.contains(pr)) {
      for (const auto& [r2, p2] : standard_hierarchy())
        if (r2 == pr) { pr = p2; break; }
    }
    const std::string name = name_of(role);
    if (name.empty()) continue;
    out.skeleton.joint_names.push_back(name);
    out.skeleton.parents.push_back(pr.empty() ? -1 : index_of_role[pr]);
    out.skeleton.rest_local.push_back({});
    index_of_role[role] = static_cast<int>(out.skeleton.size() - 1);
    out.expected[role] = name;
  }
  for (const auto& [name, parent_name] : extras) {
    out.skeleton.joint_names.push_back(name);
    out.skeleton.parents.push_back(parent_name.empty() ? -1 : *out.skeleton.find(parent_name));
    out.skeleton.rest_local.push_back({});
  }
  EXPECT_TRUE(out.skeleton.validate().ok()) << out.skeleton.validate().message();
  return out;
}

std::map<std::string, std::string> named_roles(const Skeleton& s, const HumanoidMapping& m) {
  std::map<std::string, std::string> result;
  for (const auto& [role, joint] : m.roles) result[role] = s.joint_names[joint];
  return result;
}

void expect_style(const Styled& styled) {
  auto mapping = dx::map_humanoid(styled.skeleton);
  ASSERT_TRUE(mapping.ok()) << mapping.error().message;
  EXPECT_EQ(named_roles(styled.skeleton, *mapping), styled.expected);
  EXPECT_TRUE(mapping->missing_required.empty());
}

std::string cap(std::string s) {
  s[0] = static_cast<char>(std::toupper(s[0]));
  return s;
}
// "leftUpperArm" -> {"left", "UpperArm"}; "hips" -> {"", "Hips"}.
std::pair<std::string, std::string> split_role(const std::string& role) {
  if (role.starts_with("left")) return {"left", role.substr(4)};
  if (role.starts_with("right")) return {"right", role.substr(5)};
  return {"", cap(role)};
}

TEST(HumanoidRoles, TablesFollowVrm10) {
  const auto roles = dx::humanoid_role_names();
  EXPECT_EQ(roles.size(), 55u);
  std::set<std::string_view> unique(roles.begin(), roles.end());
  EXPECT_EQ(unique.size(), roles.size());
  const auto required = dx::humanoid_required_roles();
  EXPECT_EQ(required.size(), 15u);
  for (auto r : required) EXPECT_TRUE(unique.contains(r)) << r;
  EXPECT_TRUE(dx::is_humanoid_role("leftThumbMetacarpal"));
  EXPECT_FALSE(dx::is_humanoid_role("leftThumbIntermediate"));  // VRM 0.x name
  EXPECT_EQ(dx::humanoid_mirror_role("leftIndexDistal"), "rightIndexDistal");
  EXPECT_EQ(dx::humanoid_mirror_role("rightFoot"), "leftFoot");
  EXPECT_EQ(dx::humanoid_mirror_role("neck"), "neck");
}

TEST(HumanoidNames, SideAndBodyFromCommonPatterns) {
  struct Case {
    const char* name;
    dx::JointNameParts::Side side;
    const char* body;
  };
  using S = dx::JointNameParts;
  const Case cases[] = {
      {"UpperArm_R", S::kRight, "upperarm"}, {"RightArm", S::kRight, "arm"},
      {"Right arm", S::kRight, "arm"},       {"upperarm_r", S::kRight, "upperarm"},
      {"L_UpperArm", S::kLeft, "upperarm"},  {"Bip01 R UpperArm", S::kRight, "upperarm"},
      {"thigh_l", S::kLeft, "thigh"},        {"mixamorig:LeftForeArm", S::kLeft, "forearm"},
      {"J_Bip_L_Index1", S::kLeft, "index1"}, {"UpperArmR", S::kRight, "upperarm"},
      {"LFingers", S::kLeft, "fingers"},      {"upper_arm.L", S::kLeft, "upperarm"},
      {"lefthand", S::kLeft, "hand"},         {"Hips", S::kNone, "hips"},
      {"ShoulderR_1", S::kRight, "shoulder1"},
  };
  for (const Case& c : cases) {
    const auto parts = dx::parse_joint_name(c.name);
    EXPECT_EQ(parts.side, c.side) << c.name;
    EXPECT_EQ(parts.body, c.body) << c.name;
    EXPECT_FALSE(parts.terminal) << c.name;
  }
  EXPECT_TRUE(dx::parse_joint_name("HeadTop_End").terminal);
  EXPECT_TRUE(dx::parse_joint_name("RightIndexTip").terminal);
  EXPECT_TRUE(dx::parse_joint_name("Index2L_end").terminal);
}

// Mixamo: Hips, Spine, Spine1, Spine2, LeftShoulder, LeftArm, LeftForeArm, LeftHandIndex1..
std::string mixamo(const std::string& role, const std::string& prefix) {
  static const std::map<std::string, std::string> body = {
      {"Hips", "Hips"}, {"Spine", "Spine"}, {"Chest", "Spine1"}, {"UpperChest", "Spine2"}, {"Neck", "Neck"},
      {"Head", "Head"}, {"Shoulder", "Shoulder"}, {"UpperArm", "Arm"}, {"LowerArm", "ForeArm"}, {"Hand", "Hand"},
      {"UpperLeg", "UpLeg"}, {"LowerLeg", "Leg"}, {"Foot", "Foot"}, {"Toes", "ToeBase"}};
  auto [side, part] = split_role(role);
  if (auto it = body.find(part); it != body.end()) return prefix + cap(side) + it->second;
  // Fingers: ThumbMetacarpal -> HandThumb1, IndexIntermediate -> HandIndex2.
  for (const char* f : {"Thumb", "Index", "Middle", "Ring", "Little"}) {
    if (!part.starts_with(f)) continue;
    const std::string seg = part.substr(std::string(f).size());
    const int n = (seg == "Metacarpal" || (seg == "Proximal" && std::string(f) != "Thumb")) ? 1
                  : (seg == "Intermediate" || seg == "Proximal") ? 2 : 3;
    const std::string finger = std::string(f) == "Little" ? "Pinky" : f;
    return prefix + cap(side) + "Hand" + finger + std::to_string(n);
  }
  return "";
}

TEST(HumanoidNames, MixamoWithAndWithoutPrefix) {
  for (const std::string prefix : {"mixamorig:", ""}) {
    SCOPED_TRACE(prefix);
    expect_style(build_style([&](const std::string& r) { return mixamo(r, prefix); },
                             {{prefix + "HeadTop_End", prefix + "Head"},
                              {prefix + "LeftHandIndex4", prefix + "LeftHandIndex3"},
                              {prefix + "RightToe_End", prefix + "RightToeBase"}}));
  }
}

TEST(HumanoidNames, UnrealMannequin) {
  static const std::map<std::string, std::string> body = {
      {"Hips", "pelvis"}, {"Spine", "spine_01"}, {"Chest", "spine_02"}, {"UpperChest", "spine_03"},
      {"Neck", "neck_01"}, {"Head", "head"}, {"Shoulder", "clavicle"}, {"UpperArm", "upperarm"},
      {"LowerArm", "lowerarm"}, {"Hand", "hand"}, {"UpperLeg", "thigh"}, {"LowerLeg", "calf"},
      {"Foot", "foot"}, {"Toes", "ball"}};
  expect_style(build_style([](const std::string& role) -> std::string {
    auto [side, part] = split_role(role);
    const std::string suffix = side.empty() ? "" : side == "left" ? "_l" : "_r";
    if (auto it = body.find(part); it != body.end()) return it->second + suffix;
    for (const char* f : {"Thumb", "Index", "Middle", "Ring", "Little"}) {
      if (!part.starts_with(f)) continue;
      const std::string seg = part.substr(std::string(f).size());
      const int n = (seg == "Metacarpal" || (seg == "Proximal" && std::string(f) != "Thumb")) ? 1
                    : (seg == "Intermediate" || seg == "Proximal") ? 2 : 3;
      std::string finger = std::string(f) == "Little" ? "pinky" : f;
      finger[0] = static_cast<char>(std::tolower(finger[0]));
      return finger + "_0" + std::to_string(n) + suffix;
    }
    return "";
  }, {{"index_metacarpal_l", "hand_l"}, {"ik_hand_root", ""}}));
}

TEST(HumanoidNames, MaxBiped) {
  // Bip01 L Finger0/01/02 is the thumb, Finger1/11/12 the index, ...
  static const std::map<std::string, std::string> body = {
      {"Hips", "Pelvis"}, {"Spine", "Spine"}, {"Chest", "Spine1"}, {"UpperChest", "Spine2"},
      {"Neck", "Neck"}, {"Head", "Head"}, {"Shoulder", "Clavicle"}, {"UpperArm", "UpperArm"},
      {"LowerArm", "Forearm"}, {"Hand", "Hand"}, {"UpperLeg", "Thigh"}, {"LowerLeg", "Calf"},
      {"Foot", "Foot"}, {"Toes", "Toe0"}};
  expect_style(build_style([](const std::string& role) -> std::string {
    auto [side, part] = split_role(role);
    const std::string s = side.empty() ? "" : side == "left" ? "L " : "R ";
    if (auto it = body.find(part); it != body.end()) return "Bip01 " + s + it->second;
    const char* fingers[] = {"Thumb", "Index", "Middle", "Ring", "Little"};
    for (int f = 0; f < 5; ++f) {
      if (!part.starts_with(fingers[f])) continue;
      const std::string seg = part.substr(std::string(fingers[f]).size());
      const bool first = seg == "Metacarpal" || (seg == "Proximal" && f != 0);
      const bool second = !first && (seg == "Intermediate" || seg == "Proximal");
      return "Bip01 " + s + "Finger" + std::to_string(f) + (first ? "" : second ? "1" : "2");
    }
    return "";
  }, {{"Bip01", ""}}));
}

TEST(HumanoidNames, VRoid) {
  expect_style(build_style([](const std::string& role) -> std::string {
    auto [side, part] = split_role(role);
    const std::string s = side.empty() ? "C_" : side == "left" ? "L_" : "R_";
    for (const char* f : {"Thumb", "Index", "Middle", "Ring", "Little"}) {
      if (!part.starts_with(f)) continue;
      const std::string seg = part.substr(std::string(f).size());
      const int n = (seg == "Metacarpal" || (seg == "Proximal" && std::string(f) != "Thumb")) ? 1
                    : (seg == "Intermediate" || seg == "Proximal") ? 2 : 3;
      return "J_Bip_" + s + f + std::to_string(n);
    }
    return "J_Bip_" + s + (part == "Toes" ? "ToeBase" : part);
  }));
}

TEST(HumanoidNames, SuffixAndPrefixSidesWithoutFingers) {
  // "UpperArm_R", "Shoulder_R", "Hand_R", "thigh_l", "calf_l", "L_UpperArm", "Right arm".
  const std::map<std::string, std::string> styles[] = {
      {{"Hips", "Hips"}, {"Spine", "Spine"}, {"Chest", "Chest"}, {"Neck", "Neck"}, {"Head", "Head"},
       {"Shoulder", "Shoulder_{S}"}, {"UpperArm", "UpperArm_{S}"}, {"LowerArm", "LowerArm_{S}"},
       {"Hand", "Hand_{S}"}, {"UpperLeg", "thigh_{s}"}, {"LowerLeg", "calf_{s}"}, {"Foot", "foot_{s}"}},
      {{"Hips", "pelvis"}, {"Spine", "spine"}, {"Neck", "neck"}, {"Head", "head"},
       {"Shoulder", "{S}_Clavicle"}, {"UpperArm", "{S}_UpperArm"}, {"LowerArm", "{S}_Forearm"},
       {"Hand", "{S}_Hand"}, {"UpperLeg", "{S}_Thigh"}, {"LowerLeg", "{S}_Shin"}, {"Foot", "{S}_Foot"},
       {"Toes", "{S}_Toe"}},
      {{"Hips", "Hips"}, {"Spine", "Spine"}, {"Chest", "Chest"}, {"Neck", "Neck"}, {"Head", "Head"},
       {"Shoulder", "{Side} shoulder"}, {"UpperArm", "{Side} arm"}, {"LowerArm", "{Side} elbow"},
       {"Hand", "{Side} wrist"}, {"UpperLeg", "{Side} leg"}, {"LowerLeg", "{Side} knee"},
       {"Foot", "{Side} ankle"}},
      {{"Hips", "hips"}, {"Spine", "spine"}, {"Chest", "chest"}, {"Neck", "neck"}, {"Head", "head"},
       {"Shoulder", "shoulder.{S}"}, {"UpperArm", "upper_arm.{S}"}, {"LowerArm", "forearm.{S}"},
       {"Hand", "hand.{S}"}, {"UpperLeg", "thigh.{S}"}, {"LowerLeg", "shin.{S}"}, {"Foot", "foot.{S}"},
       {"Toes", "toe.{S}"}},
  };
  for (const auto& style : styles) {
    Styled styled = build_style([&](const std::string& role) -> std::string {
      auto [side, part] = split_role(role);
      auto it = style.find(part);
      if (it == style.end()) return "";
      std::string name = it->second;
      auto sub = [&](const std::string& key, const std::string& value) {
        if (auto p = name.find(key); p != std::string::npos) name.replace(p, key.size(), value);
      };
      sub("{S}", side == "left" ? "L" : "R");
      sub("{s}", side == "left" ? "l" : "r");
      sub("{Side}", side == "left" ? "Left" : "Right");
      return name;
    });
    SCOPED_TRACE(styled.skeleton.joint_names[5]);
    // "Right leg" is the upper leg here because the knee is named.
    expect_style(styled);
  }
}

TEST(HumanoidNames, CollarShoulderElbowWrist) {
  // Mocap style: Collar is the clavicle and Shoulder the upper arm.
  Styled styled = build_style([](const std::string& role) -> std::string {
    static const std::map<std::string, std::string> body = {
        {"Hips", "Hips"}, {"Spine", "Ab"}, {"Chest", "Chest"}, {"Neck", "Neck"}, {"Head", "Head"},
        {"Shoulder", "Collar"}, {"UpperArm", "Shoulder"}, {"LowerArm", "Elbow"}, {"Hand", "Wrist"},
        {"UpperLeg", "Hip"}, {"LowerLeg", "Knee"}, {"Foot", "Ankle"}, {"Toes", "Toes"}};
    auto [side, part] = split_role(role);
    auto it = body.find(part);
    return it == body.end() ? "" : cap(side) + it->second;
  });
  expect_style(styled);
}

TEST(HumanoidNames, SpineChainFromHierarchy) {
  // Unnamed spine joints between hips and neck: 1, 2, 3 and 4 of them.
  for (int n = 1; n <= 4; ++n) {
    Skeleton s;
    auto add = [&](const std::string& name, int parent) {
      s.joint_names.push_back(name);
      s.parents.push_back(parent);
      s.rest_local.push_back({});
      return static_cast<int>(s.size() - 1);
    };
    int j = add("Hips", -1);
    std::vector<std::string> chain;
    for (int k = 0; k < n; ++k) {
      chain.push_back("Torso" + std::to_string(k));
      j = add(chain.back(), j);
    }
    add("Head", add("Neck", j));
    auto m = dx::map_humanoid(s);
    ASSERT_TRUE(m.ok());
    auto names = named_roles(s, *m);
    SCOPED_TRACE(n);
    EXPECT_EQ(names["spine"], chain.front());
    const std::string chest = n >= 2 ? chain[n == 2 ? 1 : n - 2] : "";
    const std::string upper_chest = n >= 3 ? chain.back() : "";
    EXPECT_EQ(names.contains("chest") ? names["chest"] : "", chest);
    EXPECT_EQ(names.contains("upperChest") ? names["upperChest"] : "", upper_chest);
  }
}

TEST(HumanoidNames, MissingRequiredRolesAreNamed) {
  // Upper body only, and no left hand.
  Styled styled = build_style([](const std::string& role) -> std::string {
    if (role.find("Leg") != std::string::npos || role.ends_with("Foot") || role.ends_with("Toes")) return "";
    if (role.starts_with("left") && role != "leftShoulder" && role != "leftUpperArm" && role != "leftLowerArm") return "";
    return mixamo(role, "");
  });
  auto m = dx::map_humanoid(styled.skeleton);
  ASSERT_TRUE(m.ok());
  const std::vector<std::string> expected = {"leftUpperLeg", "leftLowerLeg", "leftFoot", "rightUpperLeg",
                                             "rightLowerLeg", "rightFoot", "leftHand"};
  EXPECT_EQ(std::set<std::string>(m->missing_required.begin(), m->missing_required.end()),
            std::set<std::string>(expected.begin(), expected.end()));
  EXPECT_TRUE(std::find(m->missing_optional.begin(), m->missing_optional.end(), "leftIndexProximal") !=
              m->missing_optional.end());
  EXPECT_EQ(m->roles.size() + m->missing_required.size() + m->missing_optional.size(), 55u);
}

TEST(HumanoidNames, NoHumanoidAtAll) {
  Skeleton s;
  s.joint_names = {"Root", "Boom", "Bucket"};
  s.parents = {-1, 0, 1};
  s.rest_local.resize(3);
  auto m = dx::map_humanoid(s);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->roles.empty());
  EXPECT_EQ(m->missing_required.size(), 15u);
}

TEST(HumanoidNames, InvalidSkeletonIsAnError) {
  Skeleton s;
  s.joint_names = {"Hips", "Hips"};
  s.parents = {-1, 0};
  s.rest_local.resize(2);
  auto m = dx::map_humanoid(s);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("Hips"), std::string::npos);
}

TEST(HumanoidNames, HandBelowTheForearmBeatsAStrayHandNode) {
  // RobotExpressive's layout: a "HandR" mesh node outside the arm, and three palm joints (one
  // per finger group) under the forearm; the middle one, Palm2R, stands in for the hand.
  Skeleton s;
  auto add = [&](const std::string& name, const std::string& parent) {
    s.joint_names.push_back(name);
    s.parents.push_back(parent.empty() ? -1 : *s.find(parent));
    s.rest_local.push_back({});
  };
  add("Root", "");
  add("HandR", "Root");
  add("Hips", "Root");
  add("UpperArmR", "Hips");
  add("LowerArmR", "UpperArmR");
  add("Palm1R", "LowerArmR");
  add("IndexR", "Palm1R");
  add("Index2R", "IndexR");
  add("Index2R_end", "Index2R");
  add("Palm2R", "LowerArmR");
  add("Palm3R", "LowerArmR");
  auto m = dx::map_humanoid(s);
  ASSERT_TRUE(m.ok());
  auto names = named_roles(s, *m);
  EXPECT_EQ(names["rightHand"], "Palm2R");
  EXPECT_EQ(names["rightIndexProximal"], "IndexR");  // under the forearm, though not under Palm2R
  EXPECT_EQ(names["rightIndexIntermediate"], "Index2R");
  EXPECT_FALSE(names.contains("rightIndexDistal"));
}

TEST(HumanoidNames, OddNamesNeverCrash) {
  Skeleton s;
  const char* names[] = {"", ":", "|||", "L", "R", "Left", "Right", "123", "mixamorig:", "Bip01", "__",
                         "Left Right", "l_r", "LEFTHAND", "handhandhand", "Index99999999999999999L",
                         "thumb_metacarpal_proximal", "\xff\xfe"};
  for (const char* n : names) {
    s.joint_names.push_back(n);
    s.parents.push_back(static_cast<int>(s.size()) - 2);
    s.rest_local.push_back({});
  }
  auto m = dx::map_humanoid(s);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->roles.size() + m->missing_required.size() + m->missing_optional.size(), 55u);
  EXPECT_EQ(dx::parse_joint_name("LEFTHAND").side, dx::JointNameParts::kLeft);
}

// ---- Mapping file ------------------------------------------------------------------------

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path path = fs::path(DEIXIS_TEST_BINARY_DIR) / name;
  std::ofstream(path) << text;
  return path;
}

Styled mixamo_rig() {
  return build_style([](const std::string& r) { return mixamo(r, "mixamorig:"); },
                     {{"mixamorig:LeftHandHelper", "mixamorig:LeftForeArm"}});
}

TEST(HumanoidMappingFile, OverridesUnmapsAndKeepsTheRest) {
  Styled rig = mixamo_rig();
  const auto path = write_temp("override_mapping.json",
                               R"({"leftHand": "mixamorig:LeftHandHelper", "jaw": null, "rightToes": null})");
  auto m = dx::map_humanoid(rig.skeleton, {.mapping_file = path.string()});
  ASSERT_TRUE(m.ok()) << m.error().message;
  auto names = named_roles(rig.skeleton, *m);
  EXPECT_EQ(names["leftHand"], "mixamorig:LeftHandHelper");
  EXPECT_FALSE(names.contains("rightToes"));
  EXPECT_EQ(names["rightHand"], "mixamorig:RightHand");  // from the names
  EXPECT_EQ(names["hips"], "mixamorig:Hips");
  EXPECT_NE(m->source.find("mapping file"), std::string::npos);
}

TEST(HumanoidMappingFile, ErrorsNameTheFileAndTheKey) {
  Styled rig = mixamo_rig();
  struct Case {
    const char* file;
    const char* text;
    std::vector<std::string> must_contain;
  };
  const Case cases[] = {
      {"bad_role.json", R"({"leftHand": "mixamorig:LeftHand", "leftWing": "mixamorig:Hips"})", {"bad_role.json", "leftWing", "unknown"}},
      {"bad_joint.json", R"({"leftHand": "NoSuchBone"})", {"bad_joint.json", "leftHand", "NoSuchBone"}},
      {"bad_value.json", R"({"leftHand": 3})", {"bad_value.json", "leftHand"}},
      {"not_object.json", R"(["leftHand"])", {"not_object.json"}},
      {"not_json.json", R"({"leftHand": )", {"not_json.json", "JSON"}},
      {"twice.json", R"({"leftHand": "mixamorig:Hips", "hips": "mixamorig:Hips"})", {"twice.json", "mixamorig:Hips"}},
  };
  for (const Case& c : cases) {
    const auto path = write_temp(c.file, c.text);
    auto m = dx::map_humanoid(rig.skeleton, {.mapping_file = path.string()});
    ASSERT_FALSE(m.ok()) << c.file;
    for (const auto& s : c.must_contain) EXPECT_NE(m.error().message.find(s), std::string::npos) << m.error().message;
  }
  auto missing = dx::map_humanoid(rig.skeleton, {.mapping_file = "/nonexistent/roles.json"});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/roles.json"), std::string::npos);
}

// ---- VRM ---------------------------------------------------------------------------------

// A rig whose names say nothing: only the VRM extension can map it.
Skeleton anonymous_rig(size_t n) {
  Skeleton s;
  for (size_t i = 0; i < n; ++i) {
    s.joint_names.push_back("node" + std::to_string(i));
    s.parents.push_back(i == 0 ? -1 : static_cast<int>(i - 1));
    s.rest_local.push_back({});
  }
  return s;
}

TEST(HumanoidVrm, Vrm10HumanBonesObject) {
  Skeleton s = anonymous_rig(6);
  const std::string ext = R"({"VRMC_vrm": {"specVersion": "1.0", "humanoid": {"humanBones": {
      "hips": {"node": 1}, "spine": {"node": 2}, "head": {"node": 4}, "leftThumbProximal": {"node": 5},
      "futureBone": {"node": 3}}}}})";
  auto m = dx::map_humanoid(s, {.vrm_extension_json = ext});
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->joint("hips"), 1);
  EXPECT_EQ(m->joint("spine"), 2);
  EXPECT_EQ(m->joint("head"), 4);
  EXPECT_EQ(m->joint("leftThumbProximal"), 5);
  EXPECT_EQ(m->roles.size(), 4u);
  EXPECT_EQ(m->source, "vrm");
}

TEST(HumanoidVrm, Vrm0xListConvertsThumbNames) {
  Skeleton s = anonymous_rig(6);
  // The extension object itself (what Model::extras["vrm_humanoid"] holds).
  const std::string ext = R"({"humanoid": {"humanBones": [
      {"bone": "hips", "node": 0}, {"bone": "leftThumbProximal", "node": 3},
      {"bone": "leftThumbIntermediate", "node": 4}, {"bone": "leftThumbDistal", "node": 5}]}})";
  auto m = dx::map_humanoid(s, {.vrm_extension_json = R"({"VRM": )" + ext.substr(0) + "}"});
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->joint("hips"), 0);
  EXPECT_EQ(m->joint("leftThumbMetacarpal"), 3);
  EXPECT_EQ(m->joint("leftThumbProximal"), 4);
  EXPECT_EQ(m->joint("leftThumbDistal"), 5);
}

TEST(HumanoidVrm, NodeNamesResolveIndicesAndVrmBeatsNames) {
  // The names would say hips = "Hips"; the VRM says the node called "Pelvis".
  Skeleton s;
  s.joint_names = {"Hips", "Pelvis", "Spine"};
  s.parents = {-1, 0, 1};
  s.rest_local.resize(3);
  HumanoidOptions options;
  options.vrm_extension_json = R"({"humanBones": {"hips": {"node": 7}, "spine": {"node": 2}}})";
  options.node_names = {"a", "b", "Spine", "c", "d", "e", "f", "Pelvis"};
  auto m = dx::map_humanoid(s, options);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->joint("hips"), 1);
  EXPECT_EQ(m->joint("spine"), 2);
}

TEST(HumanoidVrm, ResolvedHumanBonesFromTheImporter) {
  Skeleton s = anonymous_rig(4);
  std::map<std::string, std::string> extras = {
      {"vrm_human_bones", R"({"hips": "node0", "leftThumbIntermediate": "node3"})"}, {"vrm_version", "0"},
      {"vrm_humanoid", R"({"humanoid": {"humanBones": []}})"}};
  auto m = dx::map_humanoid(s, dx::humanoid_options_from_extras(extras));
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->joint("hips"), 0);
  EXPECT_EQ(m->joint("leftThumbProximal"), 3);
  extras["vrm_human_bones"] = R"({"hips": "missing"})";
  auto bad = dx::map_humanoid(s, dx::humanoid_options_from_extras(extras));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("missing"), std::string::npos);
}

TEST(HumanoidVrm, BrokenExtensionsAreErrors) {
  Skeleton s = anonymous_rig(3);
  const char* cases[] = {
      "not json", R"({"VRMC_vrm": {}})", R"({"humanBones": 3})", R"({"humanBones": {"hips": {"node": 9}}})",
      R"({"humanBones": {"hips": {"node": "x"}}})", R"({"humanBones": [{"bone": "hips"}]})"};
  for (const char* c : cases) {
    auto m = dx::map_humanoid(s, {.vrm_extension_json = c});
    ASSERT_FALSE(m.ok()) << c;
    EXPECT_NE(m.error().message.find("VRM"), std::string::npos) << m.error().message;
  }
}

TEST(HumanoidVrm, MappingFileBeatsVrm) {
  Skeleton s = anonymous_rig(3);
  const auto path = write_temp("vrm_override.json", R"({"hips": "node2"})");
  auto m = dx::map_humanoid(s, {.vrm_extension_json = R"({"humanBones": {"hips": {"node": 0}, "spine": {"node": 1}}})",
                                .mapping_file = path.string()});
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->joint("hips"), 2);
  EXPECT_EQ(m->joint("spine"), 1);
}

// ---- Real files --------------------------------------------------------------------------

std::map<std::string, std::string> map_file_skeleton(const Skeleton& s, const dx::HumanoidOptions& options = {}) {
  auto m = dx::map_humanoid(s, options);
  EXPECT_TRUE(m.ok()) << m.error().message;
  if (!m.ok()) return {};
  EXPECT_TRUE(m->missing_required.empty()) << "first missing: " << m->missing_required.front();
  return named_roles(s, *m);
}

TEST(HumanoidFiles, TrainerMapsEveryRoleByItsOwnName) {
  const std::string path = std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb";
  auto model = dx::load_gltf(path);
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto names = map_file_skeleton(model->skeleton, dx::humanoid_options_from_extras(model->extras));
  // Every role but the jaw, each on the joint named after it ("leftIndexProximal" -> "LeftIndexProximal").
  for (std::string_view role : dx::humanoid_role_names()) {
    if (role == "jaw") continue;
    EXPECT_EQ(names[std::string(role)], cap(std::string(role))) << role;
  }
}

TEST(HumanoidFiles, RobotExpressive) {
  const std::string path = std::string(DEIXIS_SHARED_DATA_DIR) + "/characters/RobotExpressive.glb";
  if (!fs::exists(path)) GTEST_SKIP() << path << " not present (../shared/data is optional)";
  auto model = dx::load_gltf(path, {.load_animations = false, .decode_images = false});
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto names = map_file_skeleton(model->skeleton, dx::humanoid_options_from_extras(model->extras));
  EXPECT_EQ(names["hips"], "Hips");
  EXPECT_EQ(names["head"], "Head");
  EXPECT_EQ(names["leftUpperArm"], "UpperArmL");
  EXPECT_EQ(names["rightLowerArm"], "LowerArmR");
  EXPECT_EQ(names["rightHand"], "Palm2R");  // no wrist joint: the middle metacarpal stands in
  EXPECT_EQ(names["rightIndexProximal"], "IndexR");
  EXPECT_EQ(names["rightIndexIntermediate"], "Index2R");
  EXPECT_EQ(names["leftUpperLeg"], "UpperLegL");
  EXPECT_EQ(names["rightLowerLeg"], "LowerLegR");
  EXPECT_FALSE(names.contains("rightIndexDistal"));  // Index2R_end is an end joint
}

TEST(HumanoidFiles, BandaiBvh) {
  const fs::path dir = fs::path(DEIXIS_SHARED_DATA_DIR) / "bvh" / "bandai";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " not present (../shared/data is optional)";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".bvh") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  auto bvh = dx::load_bvh(files.front().string());
  ASSERT_TRUE(bvh.ok()) << bvh.error().message;
  auto names = map_file_skeleton(bvh->skeleton);
  EXPECT_EQ(names["hips"], "Hips");  // not joint_Root above it
  EXPECT_EQ(names["spine"], "Spine");
  EXPECT_EQ(names["chest"], "Chest");
  EXPECT_EQ(names["rightShoulder"], "Shoulder_R");
  EXPECT_EQ(names["rightUpperArm"], "UpperArm_R");
  EXPECT_EQ(names["rightLowerArm"], "LowerArm_R");
  EXPECT_EQ(names["rightHand"], "Hand_R");
  EXPECT_EQ(names["leftToes"], "Toes_L");
}

TEST(HumanoidFiles, CmuAndMocapBvh) {
  const fs::path cmu = "/usr/share/assimp/models/BVH/01_01.bvh";
  const fs::path boxing = "/usr/share/assimp/models/BVH/Boxing_Toes.bvh";
  if (!fs::exists(cmu) || !fs::exists(boxing)) GTEST_SKIP() << "assimp-testmodels BVH files not installed";
  auto a = dx::load_bvh(cmu.string());
  ASSERT_TRUE(a.ok()) << a.error().message;
  auto names = map_file_skeleton(a->skeleton);
  EXPECT_EQ(names["leftUpperLeg"], "LeftUpLeg");  // not LHipJoint above it
  EXPECT_EQ(names["leftLowerLeg"], "LeftLeg");
  EXPECT_EQ(names["rightShoulder"], "RightShoulder");
  EXPECT_EQ(names["rightUpperArm"], "RightArm");
  EXPECT_EQ(names["rightLowerArm"], "RightForeArm");
  EXPECT_EQ(names["rightHand"], "RightHand");
  EXPECT_EQ(names["neck"], "Neck");

  auto b = dx::load_bvh(boxing.string());
  ASSERT_TRUE(b.ok()) << b.error().message;
  auto names_b = map_file_skeleton(b->skeleton);
  EXPECT_EQ(names_b["leftShoulder"], "LeftCollar");
  EXPECT_EQ(names_b["leftUpperArm"], "LeftShoulder");
  EXPECT_EQ(names_b["leftHand"], "LeftWrist");
  EXPECT_EQ(names_b["spine"], "Ab");
  EXPECT_EQ(names_b["rightUpperLeg"], "RightHip");
}

}  // namespace
