#include "deixis/gesture/cluster.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "deixis/anim/fk.hpp"

#include "deixis/anim/humanoid.hpp"

namespace dx {

const char* arm_name(Arm arm) { return arm == Arm::kRight ? "right" : "left"; }

Result<Arm> parse_arm(std::string_view text) {
  if (text == "right") return Arm::kRight;
  if (text == "left") return Arm::kLeft;
  return make_error("arm '{}': expected right or left", text);
}

const GestureExample* GestureCluster::find(std::string_view example_name) const {
  for (const auto& example : examples)
    if (example.name == example_name) return &example;
  return nullptr;
}

namespace {

// Splits a joint name into lower-case words: "mixamorig:RightForeArm" -> mixamorig right fore
// arm, "UpperArm_R" -> upper arm r, "Index2R" -> index 2 r.
std::vector<std::string> words_of(std::string_view name) {
  std::vector<std::string> words;
  std::string current;
  auto flush = [&] {
    if (!current.empty()) words.push_back(current);
    current.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    const bool upper = std::isupper(c);
    const bool digit = std::isdigit(c);
    if (!current.empty()) {
      const unsigned char prev = static_cast<unsigned char>(name[i - 1]);
      const bool boundary = (upper && !std::isupper(prev)) || (digit != bool(std::isdigit(prev)));
      if (boundary) flush();
    }
    current.push_back(static_cast<char>(std::tolower(c)));
  }
  flush();
  return words;
}

enum class Part { kNone, kShoulder, kUpperArm, kLowerArm, kHand, kIndex1, kIndex2, kIndex3, kIndexTip };

// Side and arm part of a joint name, from common naming patterns (VRM / Mixamo / UpperArm_R /
// Blender .R / RobotExpressive IndexR, Index2R).
struct NamedPart {
  int side = 0;  // +1 right, -1 left, 0 none
  Part part = Part::kNone;
};

NamedPart classify(std::string_view name) {
  NamedPart result;
  std::string rest;
  for (const auto& word : words_of(name)) {
    if (word == "mixamorig" || word == "bip" || word == "bip01" || word == "def" || word == "j" ||
        word == "bone" || word == "jnt")
      continue;
    if (word == "right" || word == "r") {
      result.side = 1;
      continue;
    }
    if (word == "left" || word == "l") {
      result.side = -1;
      continue;
    }
    rest += word;
  }
  static const std::pair<const char*, Part> kNames[] = {
      {"shoulder", Part::kShoulder},      {"clavicle", Part::kShoulder},
      {"collar", Part::kShoulder},        {"upperarm", Part::kUpperArm},
      {"arm", Part::kUpperArm},           {"lowerarm", Part::kLowerArm},
      {"forearm", Part::kLowerArm},       {"elbow", Part::kLowerArm},
      {"hand", Part::kHand},              {"wrist", Part::kHand},
      {"indexproximal", Part::kIndex1},   {"index1", Part::kIndex1},
      {"index", Part::kIndex1},           {"handindex1", Part::kIndex1},
      {"indexintermediate", Part::kIndex2}, {"index2", Part::kIndex2},
      {"handindex2", Part::kIndex2},      {"indexdistal", Part::kIndex3},
      {"index3", Part::kIndex3},          {"handindex3", Part::kIndex3},
      {"indextip", Part::kIndexTip},      {"index4", Part::kIndexTip},
      {"handindex4", Part::kIndexTip},    {"indexend", Part::kIndexTip},
  };
  for (const auto& [text, part] : kNames)
    if (rest == text) result.part = part;
  return result;
}

bool is_descendant(const Skeleton& skeleton, int joint, int ancestor) {
  for (int j = joint; j != Skeleton::kNoParent; j = skeleton.parents[j])
    if (j == ancestor) return true;
  return false;
}

Result<GestureArmJoints> find_arm_chain_by_names(const Skeleton& skeleton, Arm arm) {
  const int want_side = arm == Arm::kRight ? 1 : -1;
  GestureArmJoints chain;
  auto assign = [](int& slot, int joint) {
    if (slot < 0) slot = joint;
  };
  for (size_t i = 0; i < skeleton.size(); ++i) {
    const NamedPart named = classify(skeleton.joint_names[i]);
    if (named.side != want_side) continue;
    const int j = static_cast<int>(i);
    switch (named.part) {
      case Part::kShoulder: assign(chain.shoulder, j); break;
      case Part::kUpperArm: assign(chain.upper_arm, j); break;
      case Part::kLowerArm: assign(chain.lower_arm, j); break;
      case Part::kHand: assign(chain.hand, j); break;
      case Part::kIndex1: assign(chain.index_proximal, j); break;
      case Part::kIndex2: assign(chain.index_intermediate, j); break;
      case Part::kIndex3: assign(chain.index_distal, j); break;
      case Part::kIndexTip: assign(chain.index_tip, j); break;
      case Part::kNone: break;
    }
  }
  const char* side = arm_name(arm);
  if (chain.upper_arm < 0) return make_error("skeleton: no {} upper arm joint (role {}UpperArm)", side, side);
  if (chain.lower_arm < 0) return make_error("skeleton: no {} forearm joint (role {}LowerArm)", side, side);
  if (chain.hand < 0) return make_error("skeleton: no {} hand joint (role {}Hand)", side, side);
  return chain;
}

// Drops optional joints that do not hang where they should (a badly named joint elsewhere)
// and checks the required chain shoulder -> upper arm -> forearm -> hand.
Result<GestureArmJoints> check_chain(const Skeleton& skeleton, GestureArmJoints chain, Arm arm) {
  const char* side = arm_name(arm);
  if (!is_descendant(skeleton, chain.lower_arm, chain.upper_arm) ||
      !is_descendant(skeleton, chain.hand, chain.lower_arm) || chain.lower_arm == chain.upper_arm ||
      chain.hand == chain.lower_arm)
    return make_error("skeleton: the {} arm joints '{}', '{}', '{}' are not one chain", side,
                      skeleton.joint_names[chain.upper_arm], skeleton.joint_names[chain.lower_arm],
                      skeleton.joint_names[chain.hand]);
  if (chain.shoulder >= 0 && !is_descendant(skeleton, chain.upper_arm, chain.shoulder)) chain.shoulder = -1;
  if (chain.index_proximal >= 0 && !is_descendant(skeleton, chain.index_proximal, chain.hand))
    chain.index_proximal = -1;
  if (chain.index_intermediate >= 0 &&
      (chain.index_proximal < 0 || !is_descendant(skeleton, chain.index_intermediate, chain.index_proximal)))
    chain.index_intermediate = -1;
  const int above_distal = chain.index_intermediate >= 0 ? chain.index_intermediate : chain.index_proximal;
  if (chain.index_distal >= 0 && (above_distal < 0 || !is_descendant(skeleton, chain.index_distal, above_distal)))
    chain.index_distal = -1;
  if (chain.index_tip >= 0 && (chain.index_distal < 0 || !is_descendant(skeleton, chain.index_tip, chain.index_distal)))
    chain.index_tip = -1;
  // A finger needs at least two joints to give a direction.
  if (chain.index_distal < 0) chain.index_proximal = chain.index_intermediate = -1;
  // An unnamed end joint below the distal one is the fingertip.
  if (chain.index_distal >= 0 && chain.index_tip < 0) {
    const auto children = skeleton.children(chain.index_distal);
    if (children.size() == 1) chain.index_tip = children[0];
  }
  return chain;
}

}  // namespace

Result<GestureArmJoints> find_arm_chain(const Skeleton& skeleton, Arm arm, const HumanoidOptions& humanoid) {
  // Humanoid roles first (VRM data, mapping files, the shared name matcher); the local name
  // patterns fill any arm role it leaves out, e.g. on a skeleton with no legs.
  GestureArmJoints chain;
  const std::string side = arm_name(arm);
  if (auto mapping = map_humanoid(skeleton, humanoid)) {
    auto role = [&](const char* suffix) { return mapping->joint(side + suffix).value_or(-1); };
    chain.shoulder = role("Shoulder");
    chain.upper_arm = role("UpperArm");
    chain.lower_arm = role("LowerArm");
    chain.hand = role("Hand");
    chain.index_proximal = role("IndexProximal");
    chain.index_intermediate = role("IndexIntermediate");
    chain.index_distal = role("IndexDistal");
  } else if (!humanoid.mapping_file.empty() || !humanoid.vrm_extension_json.empty()) {
    return mapping.error();
  }
  if (chain.upper_arm < 0 || chain.lower_arm < 0 || chain.hand < 0 || chain.index_distal < 0) {
    auto named = find_arm_chain_by_names(skeleton, arm);
    if (!named) {
      if (chain.upper_arm < 0 || chain.lower_arm < 0 || chain.hand < 0) return named.error();
    } else {
      auto fill = [](int& slot, int value) {
        if (slot < 0) slot = value;
      };
      fill(chain.shoulder, named->shoulder);
      fill(chain.upper_arm, named->upper_arm);
      fill(chain.lower_arm, named->lower_arm);
      fill(chain.hand, named->hand);
      fill(chain.index_proximal, named->index_proximal);
      fill(chain.index_intermediate, named->index_intermediate);
      fill(chain.index_distal, named->index_distal);
      fill(chain.index_tip, named->index_tip);
    }
  }
  return check_chain(skeleton, chain, arm);
}

Result<PointerRig> make_pointer_rig(const Skeleton& skeleton, Arm arm, const PointingOptions& options,
                                    const HumanoidOptions& humanoid) {
  auto chain = find_arm_chain(skeleton, arm, humanoid);
  if (!chain) return chain.error();
  PointerRig rig;
  rig.chain = *chain;
  rig.arm = arm;
  rig.uses_finger = options.use_fingers && chain->has_index_finger();
  rig.distal_extension = options.distal_extension;

  const auto rest = model_matrices(skeleton, Pose::rest(skeleton));
  const glm::vec3 shoulder = position_of(rest[chain->upper_arm]);
  const glm::vec3 elbow = position_of(rest[chain->lower_arm]);
  const glm::vec3 wrist = position_of(rest[chain->hand]);
  const float forearm = glm::length(wrist - elbow);
  rig.arm_length = glm::length(elbow - shoulder) + forearm;
  if (!(rig.arm_length > 0.0f))
    return make_error("skeleton: the {} arm has zero length in the rest pose", arm_name(arm));

  if (glm::length(options.hand_axis) > 0.0f) {
    rig.hand_axis_local = glm::normalize(options.hand_axis);
  } else {
    // The forearm's direction at rest, carried in the hand's frame.
    const glm::vec3 axis_model = forearm > 0.0f ? (wrist - elbow) / forearm : glm::vec3(1, 0, 0);
    rig.hand_axis_local = glm::normalize(glm::inverse(rotation_of(rest[chain->hand])) * axis_model);
  }
  rig.hand_tip_offset = options.hand_tip_offset >= 0.0f ? options.hand_tip_offset : 0.45f * forearm;
  return rig;
}

PointingFrame PointerRig::evaluate(std::span<const glm::mat4> model) const {
  PointingFrame frame;
  frame.wrist_position = position_of(model[chain.hand]);
  frame.wrist_rotation = rotation_of(model[chain.hand]);
  if (uses_finger) {
    const glm::vec3 proximal = position_of(model[chain.index_proximal]);
    const glm::vec3 distal = position_of(model[chain.index_distal]);
    glm::vec3 tip;
    if (chain.index_tip >= 0) {
      tip = position_of(model[chain.index_tip]);
    } else {
      const int before = chain.index_intermediate >= 0 ? chain.index_intermediate : chain.index_proximal;
      tip = distal + (distal - position_of(model[before])) * distal_extension;
    }
    frame.fingertip = tip;
    const glm::vec3 along = tip - proximal;
    const float length = glm::length(along);
    frame.direction = length > 0.0f ? along / length : frame.wrist_rotation * hand_axis_local;
  } else {
    frame.direction = glm::normalize(frame.wrist_rotation * hand_axis_local);
    frame.fingertip = frame.wrist_position + frame.direction * hand_tip_offset;
  }
  return frame;
}

PointingFrame pointing_at(const Skeleton& skeleton, const PointerRig& rig, const Motion& motion, double time_s) {
  return rig.evaluate(model_matrices(skeleton, sample(motion, time_s)));
}

}  // namespace dx
