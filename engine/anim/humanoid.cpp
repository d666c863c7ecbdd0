#include "deixis/anim/humanoid.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace dx {
namespace {

using namespace std::string_view_literals;

constexpr std::array kRoles = {
    "hips"sv, "spine"sv, "chest"sv, "upperChest"sv, "neck"sv, "head"sv, "leftEye"sv, "rightEye"sv, "jaw"sv,
    "leftUpperLeg"sv, "leftLowerLeg"sv, "leftFoot"sv, "leftToes"sv,
    "rightUpperLeg"sv, "rightLowerLeg"sv, "rightFoot"sv, "rightToes"sv,
    "leftShoulder"sv, "leftUpperArm"sv, "leftLowerArm"sv, "leftHand"sv,
    "rightShoulder"sv, "rightUpperArm"sv, "rightLowerArm"sv, "rightHand"sv,
    "leftThumbMetacarpal"sv, "leftThumbProximal"sv, "leftThumbDistal"sv,
    "leftIndexProximal"sv, "leftIndexIntermediate"sv, "leftIndexDistal"sv,
    "leftMiddleProximal"sv, "leftMiddleIntermediate"sv, "leftMiddleDistal"sv,
    "leftRingProximal"sv, "leftRingIntermediate"sv, "leftRingDistal"sv,
    "leftLittleProximal"sv, "leftLittleIntermediate"sv, "leftLittleDistal"sv,
    "rightThumbMetacarpal"sv, "rightThumbProximal"sv, "rightThumbDistal"sv,
    "rightIndexProximal"sv, "rightIndexIntermediate"sv, "rightIndexDistal"sv,
    "rightMiddleProximal"sv, "rightMiddleIntermediate"sv, "rightMiddleDistal"sv,
    "rightRingProximal"sv, "rightRingIntermediate"sv, "rightRingDistal"sv,
    "rightLittleProximal"sv, "rightLittleIntermediate"sv, "rightLittleDistal"sv,
};

constexpr std::array kRequired = {
    "hips"sv, "spine"sv, "head"sv,
    "leftUpperLeg"sv, "leftLowerLeg"sv, "leftFoot"sv, "rightUpperLeg"sv, "rightLowerLeg"sv, "rightFoot"sv,
    "leftUpperArm"sv, "leftLowerArm"sv, "leftHand"sv, "rightUpperArm"sv, "rightLowerArm"sv, "rightHand"sv,
};

// ---- Name parsing ------------------------------------------------------------------------

std::vector<std::string> tokenize(std::string_view name) {
  // Namespaces and paths: "mixamorig:Hips", "Armature|Hips".
  if (const size_t cut = name.find_last_of(":|"); cut != std::string_view::npos) name = name.substr(cut + 1);
  std::vector<std::string> tokens;
  std::string current;
  auto flush = [&] {
    if (!current.empty()) tokens.push_back(current);
    current.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) { flush(); continue; }
    if (!current.empty()) {
      const unsigned char prev = static_cast<unsigned char>(name[i - 1]);
      const bool next_lower = i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
      const bool camel = std::isupper(c) && (std::islower(prev) || (std::isupper(prev) && next_lower));
      const bool digit_edge = (std::isdigit(c) != 0) != (std::isdigit(prev) != 0);
      if (camel || digit_edge) flush();
    }
    current.push_back(static_cast<char>(std::tolower(c)));
  }
  flush();
  return tokens;
}

bool is_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Rig prefixes that say nothing about the body part: "Bip01", "J_Bip_C_", "DEF-", "CC_Base_".
const std::set<std::string> kPrefixNoise = {"mixamorig", "bip", "j", "c", "def", "org", "mch", "cc", "base",
                                            "rig", "armature", "jnt", "bone", "b", "joint", "sk", "bn"};
const std::set<std::string> kTerminal = {"end", "tip", "nub", "top", "site", "null", "ik", "target", "pole",
                                         "ctrl", "twist", "roll", "helper", "effector", "goal"};

JointNameParts::Side side_of(const std::string& token) {
  if (token == "l" || token == "left" || token == "lft") return JointNameParts::kLeft;
  if (token == "r" || token == "right" || token == "rt" || token == "rgt") return JointNameParts::kRight;
  return JointNameParts::kNone;
}

// ---- Candidates --------------------------------------------------------------------------

struct JointInfo {
  JointNameParts parts;
  std::string stripped;  // body without trailing digits ("spine1" -> "spine")
  int depth = 0;
};

struct Matcher {
  const Skeleton& skeleton;
  std::vector<JointInfo> info;
  std::map<std::string, int> roles;
  std::set<int> used;

  explicit Matcher(const Skeleton& s) : skeleton(s) {
    for (size_t i = 0; i < s.size(); ++i) {
      JointInfo ji;
      ji.parts = parse_joint_name(s.joint_names[i]);
      ji.stripped = ji.parts.body;
      while (!ji.stripped.empty() && std::isdigit(static_cast<unsigned char>(ji.stripped.back()))) ji.stripped.pop_back();
      const int parent = s.parents[i];
      ji.depth = parent >= 0 && parent < static_cast<int>(i) ? info[parent].depth + 1 : 0;
      info.push_back(std::move(ji));
    }
  }

  bool is_ancestor(int ancestor, int joint) const {
    for (int j = skeleton.parents[joint]; j >= 0; j = skeleton.parents[j])
      if (j == ancestor) return true;
    return false;
  }
  std::optional<int> role(std::string_view name) const {
    auto it = roles.find(std::string(name));
    if (it == roles.end()) return std::nullopt;
    return it->second;
  }
  // Never overwrites: a role set by a higher-precedence source (the mapping file) stays.
  void assign(std::string_view name, int joint) {
    if (!roles.emplace(std::string(name), joint).second) return;
    used.insert(joint);
  }
  bool available(int joint, JointNameParts::Side side) const {
    return !used.contains(joint) && !info[joint].parts.terminal && info[joint].parts.side == side;
  }

  // First joint whose name matches a synonym, trying in turn: exact names under the
  // hierarchy constraint, names without trailing digits under it, then both without it.
  // Ties go to the shallowest joint, then the lowest index.
  template <class Constraint>
  std::optional<int> find(JointNameParts::Side side, std::initializer_list<std::string_view> synonyms,
                          Constraint&& constraint) const {
    for (const bool constrained : {true, false}) {
      for (const bool stripped : {false, true}) {
        for (std::string_view synonym : synonyms) {
          std::optional<int> best;
          for (size_t j = 0; j < info.size(); ++j) {
            const int joint = static_cast<int>(j);
            if (!available(joint, side)) continue;
            const std::string& body = stripped ? info[j].stripped : info[j].parts.body;
            if (body != synonym || (stripped && body == info[j].parts.body)) continue;
            if (constrained && !constraint(joint)) continue;
            if (!best || info[j].depth < info[*best].depth) best = joint;
          }
          if (best) return best;
        }
      }
    }
    return std::nullopt;
  }
  // Constraint: below the joint of `role` when that role is mapped.
  auto below(std::string_view role_name) const {
    return [this, r = role(role_name)](int joint) { return !r || is_ancestor(*r, joint); };
  }
  void try_assign(std::string_view role_name, std::optional<int> joint) {
    if (joint) assign(role_name, *joint);
  }
};

constexpr auto kNoSide = JointNameParts::kNone;

void match_spine_chain(Matcher& m) {
  const auto hips = m.role("hips");
  if (!hips) return;
  // The chain from the hips up to the neck (or head); its joints play spine, chest, upperChest.
  std::optional<int> top = m.role("neck");
  if (!top) top = m.role("head");
  if (!top || !m.is_ancestor(*hips, *top)) return;
  std::vector<int> path;
  for (int j = m.skeleton.parents[*top]; j >= 0 && j != *hips; j = m.skeleton.parents[j]) path.push_back(j);
  std::reverse(path.begin(), path.end());
  std::erase_if(path, [&](int j) { return m.used.contains(j); });
  if (path.empty()) return;

  // Explicit names first, then the rest in order along the chain.
  std::map<std::string_view, size_t> at;  // role -> index in path
  for (size_t i = 0; i < path.size(); ++i) {
    const std::string& body = m.info[path[i]].parts.body;
    if (body == "upperchest" && !at.contains("upperChest")) at["upperChest"] = i;
    else if (body == "chest" && !at.contains("chest")) at["chest"] = i;
    else if (body == "spine" && !at.contains("spine")) at["spine"] = i;
  }
  auto taken = [&](size_t i) {
    for (auto& [r, k] : at)
      if (k == i) return true;
    return false;
  };
  auto free_between = [&](size_t lo, size_t hi) {  // [lo, hi)
    std::vector<size_t> result;
    for (size_t i = lo; i < hi && i < path.size(); ++i)
      if (!taken(i)) result.push_back(i);
    return result;
  };
  const size_t end = path.size();
  if (!at.contains("spine")) {
    size_t limit = end;
    if (at.contains("chest")) limit = at["chest"];
    else if (at.contains("upperChest")) limit = at["upperChest"];
    if (auto f = free_between(0, limit); !f.empty()) at["spine"] = f.front();
  }
  if (at.contains("spine") && !at.contains("chest")) {
    const size_t limit = at.contains("upperChest") ? at["upperChest"] : end;
    auto f = free_between(at["spine"] + 1, limit);
    if (!at.contains("upperChest") && f.size() >= 2) {
      at["chest"] = f[f.size() - 2];
      at["upperChest"] = f.back();
    } else if (!f.empty()) {
      at["chest"] = at.contains("upperChest") ? f.back() : f.front();
    }
  }
  if (at.contains("chest") && !at.contains("upperChest")) {
    if (auto f = free_between(at["chest"] + 1, end); !f.empty()) at["upperChest"] = f.back();
  }
  for (auto& [r, i] : at) m.assign(r, path[i]);
}

std::string sided(JointNameParts::Side side, std::string_view role) {
  std::string result = side == JointNameParts::kLeft ? "left" : "right";
  result += static_cast<char>(std::toupper(static_cast<unsigned char>(role[0])));
  result += role.substr(1);
  return result;
}

void match_limbs(Matcher& m, JointNameParts::Side side) {
  auto r = [&](std::string_view role) { return sided(side, role); };
  // Upper arm before the clavicle: "Shoulder" is the upper arm only in rigs that also have a
  // collar/clavicle (Collar > Shoulder > Elbow > Wrist); elsewhere it is the clavicle.
  const bool has_collar = m.find(side, {"collar", "clavicle", "clav", "collarbone"}, [](int) { return true; }).has_value();
  auto upper_arm = m.find(side, {"upperarm", "uparm", "arm", "humerus"}, [](int) { return true; });
  if (!upper_arm && has_collar) upper_arm = m.find(side, {"shoulder"}, [](int) { return true; });
  m.try_assign(r("upperArm"), upper_arm);
  m.try_assign(r("shoulder"), m.find(side, {"shoulder", "clavicle", "collar", "clav", "collarbone"}, [&](int j) {
    return !upper_arm || m.is_ancestor(j, *upper_arm);
  }));
  m.try_assign(r("lowerArm"), m.find(side, {"lowerarm", "forearm", "loarm", "lowarm", "elbow", "radius"}, m.below(r("upperArm"))));
  // "Palm2" stands in for the hand in rigs without a wrist joint (RobotExpressive).
  m.try_assign(r("hand"), m.find(side, {"hand", "wrist", "palm", "palm2", "carpal"}, m.below(r("lowerArm"))));

  auto upper_leg = m.find(side, {"upperleg", "upleg", "thigh", "femur", "hip"}, m.below("hips"));
  if (!upper_leg) {
    // "Leg" is the thigh in rigs that name the shin separately (Leg > Knee > Ankle); in Mixamo
    // (UpLeg > Leg > Foot) it is the lower leg.
    auto leg = m.find(side, {"leg"}, m.below("hips"));
    auto shin = m.find(side, {"lowerleg", "calf", "shin", "knee", "lowleg", "loleg", "crus"}, [](int) { return true; });
    if (leg && shin && m.is_ancestor(*leg, *shin)) upper_leg = leg;
  }
  m.try_assign(r("upperLeg"), upper_leg);
  m.try_assign(r("lowerLeg"), m.find(side, {"lowerleg", "leg", "calf", "shin", "knee", "lowleg", "loleg", "crus"}, m.below(r("upperLeg"))));
  m.try_assign(r("foot"), m.find(side, {"foot", "ankle"}, m.below(r("lowerLeg"))));
  m.try_assign(r("toes"), m.find(side, {"toes", "toe", "toebase", "ball", "toesbase"}, m.below(r("foot"))));
  m.try_assign(r("eye"), m.find(side, {"eye", "eyeball"}, m.below("head")));
}

// Finger joints: "IndexProximal", "LeftHandIndex1", "index_01_l", "Index2L", "Bip01 L Finger12".
struct FingerName {
  int finger = -1;    // 0 thumb .. 4 little
  int segment = -1;   // ordering hint: number or metacarpal 0 / proximal 1 / intermediate 2 / distal 3
  bool metacarpal = false;
};

std::optional<FingerName> parse_finger(const std::string& body) {
  static const std::regex named(
      "(?:hand)?(?:finger)?(thumb|index|middle|ring|pinky|pinkie|little|small|pointer)(?:finger)?"
      "(\\d*)(metacarpal|meta|proximal|prox|intermediate|inter|mid|distal|dist)?(\\d*)");
  static const std::regex biped("finger([0-4])(\\d?)");
  std::smatch match;
  FingerName f;
  if (std::regex_match(body, match, named)) {
    const std::string w = match[1];
    f.finger = w == "thumb" ? 0 : (w == "index" || w == "pointer") ? 1 : w == "middle" ? 2 : w == "ring" ? 3 : 4;
    const std::string digits = match[2].length() ? match[2].str() : match[4].str();
    const std::string word = match[3];
    if (!word.empty()) {
      f.metacarpal = word.starts_with("meta");
      f.segment = f.metacarpal ? 0 : word.starts_with("prox") ? 1 : (word.starts_with("inter") || word == "mid") ? 2 : 3;
    } else if (!digits.empty()) {
      f.segment = std::stoi(digits.substr(0, 4));
    }
    return f;
  }
  if (std::regex_match(body, match, biped)) {
    f.finger = match[1].str()[0] - '0';
    f.segment = match[2].length() ? match[2].str()[0] - '0' : 0;
    return f;
  }
  return std::nullopt;
}

void match_fingers(Matcher& m, JointNameParts::Side side) {
  static constexpr std::string_view kFinger[] = {"Thumb", "Index", "Middle", "Ring", "Little"};
  static constexpr std::string_view kThumbSegments[] = {"Metacarpal", "Proximal", "Distal"};
  static constexpr std::string_view kSegments[] = {"Proximal", "Intermediate", "Distal"};
  const auto arm = m.role(sided(side, "lowerArm"));
  std::vector<int> chains[5];
  std::map<int, int> segment;
  for (size_t j = 0; j < m.info.size(); ++j) {
    const int joint = static_cast<int>(j);
    if (!m.available(joint, side)) continue;
    const auto f = parse_finger(m.info[j].parts.body);
    if (!f || (f->metacarpal && f->finger != 0)) continue;  // VRM has no non-thumb metacarpals
    if (arm && !m.is_ancestor(*arm, joint)) continue;
    chains[f->finger].push_back(joint);
    segment[joint] = f->segment;
  }
  for (int finger = 0; finger < 5; ++finger) {
    auto& chain = chains[finger];
    // Along the chain by depth; the name's number or segment word breaks ties.
    std::stable_sort(chain.begin(), chain.end(), [&](int a, int b) {
      if (m.info[a].depth != m.info[b].depth) return m.info[a].depth < m.info[b].depth;
      return segment[a] < segment[b];
    });
    for (size_t k = 0; k < chain.size() && k < 3; ++k) {
      const std::string_view seg = finger == 0 ? kThumbSegments[k] : kSegments[k];
      m.assign(sided(side, std::string(kFinger[finger]) + std::string(seg)), chain[k]);
    }
  }
}

void match_names(Matcher& m) {
  auto any = [](int) { return true; };
  m.try_assign("hips", m.find(kNoSide, {"hips", "hip", "pelvis"}, any));
  m.try_assign("head", m.find(kNoSide, {"head"}, m.below("hips")));
  const auto head = m.role("head");
  m.try_assign("neck", m.find(kNoSide, {"neck"}, [&](int j) { return !head || m.is_ancestor(j, *head); }));
  m.try_assign("jaw", m.find(kNoSide, {"jaw"}, m.below("head")));
  for (auto side : {JointNameParts::kLeft, JointNameParts::kRight}) match_limbs(m, side);
  match_spine_chain(m);
  for (auto side : {JointNameParts::kLeft, JointNameParts::kRight}) match_fingers(m, side);
}

// ---- VRM extension -----------------------------------------------------------------------

std::string vrm0_to_vrm1(const std::string& bone) {
  // VRM 0.x thumbs are Proximal/Intermediate/Distal; VRM 1.0 calls them Metacarpal/Proximal/Distal.
  for (const char* side : {"left", "right"}) {
    const std::string prefix = std::string(side) + "Thumb";
    if (bone == prefix + "Proximal") return prefix + "Metacarpal";
    if (bone == prefix + "Intermediate") return prefix + "Proximal";
  }
  return bone;
}

Status match_vrm(Matcher& m, const HumanoidOptions& options) {
  const nlohmann::json doc = nlohmann::json::parse(options.vrm_extension_json, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return make_error("VRM humanoid extension: not a JSON object");
  const nlohmann::json* j = &doc;
  if (j->contains("extensions") && (*j)["extensions"].is_object()) j = &(*j)["extensions"];
  bool vrm0 = false;
  if (j->contains("VRMC_vrm")) {
    j = &(*j)["VRMC_vrm"];
  } else if (j->contains("VRM")) {
    j = &(*j)["VRM"];
    vrm0 = true;
  }
  if (j->is_object() && j->contains("humanoid")) j = &(*j)["humanoid"];
  if (!j->is_object() || !j->contains("humanBones"))
    return make_error("VRM humanoid extension: no humanoid.humanBones");
  const nlohmann::json& bones = (*j)["humanBones"];

  auto node_to_joint = [&](const std::string& role, const nlohmann::json& node) -> Result<int> {
    if (!node.is_number_integer() || node.get<long long>() < 0)
      return make_error("VRM humanoid extension: humanBones/{}: node is not a node index", role);
    const auto index = static_cast<size_t>(node.get<long long>());
    if (!options.node_names.empty()) {
      if (index >= options.node_names.size())
        return make_error("VRM humanoid extension: humanBones/{}: node {} out of range ({} nodes)", role, index,
                          options.node_names.size());
      if (auto joint = m.skeleton.find(options.node_names[index])) return *joint;
      return make_error("VRM humanoid extension: humanBones/{}: node {} ('{}') is not a joint", role, index,
                        options.node_names[index]);
    }
    if (index >= m.skeleton.size())
      return make_error("VRM humanoid extension: humanBones/{}: node {} out of range ({} joints)", role, index,
                        m.skeleton.size());
    return static_cast<int>(index);
  };
  auto add = [&](std::string role, const nlohmann::json& node) -> Status {
    if (vrm0) role = vrm0_to_vrm1(role);
    if (!is_humanoid_role(role) || m.role(role)) return {};  // unknown (newer spec) or set by the mapping file
    Result<int> joint = node_to_joint(role, node);
    if (!joint) return joint.error();
    if (!m.used.contains(*joint)) m.assign(role, *joint);
    return {};
  };
  if (bones.is_array()) {  // VRM 0.x: [{"bone": "hips", "node": 3}, ...]
    for (const auto& b : bones) {
      if (!b.is_object() || !b.contains("bone") || !b["bone"].is_string() || !b.contains("node"))
        return make_error("VRM humanoid extension: humanBones entry without bone/node");
      if (Status s = add(b["bone"].get<std::string>(), b["node"]); !s) return s;
    }
  } else if (bones.is_object()) {  // VRM 1.0: {"hips": {"node": 3}, ...}
    for (const auto& [role, b] : bones.items()) {
      if (!b.is_object() || !b.contains("node"))
        return make_error("VRM humanoid extension: humanBones/{}: no node", role);
      if (Status s = add(role, b["node"]); !s) return s;
    }
  } else {
    return make_error("VRM humanoid extension: humanBones is neither a list nor an object");
  }
  return {};
}

// Model::extras["vrm_human_bones"]: bone -> joint name, node indices already resolved.
Status match_vrm_resolved(Matcher& m, const HumanoidOptions& options) {
  const nlohmann::json bones = nlohmann::json::parse(options.vrm_human_bones_json, nullptr, false);
  if (bones.is_discarded() || !bones.is_object()) return make_error("VRM human bones: not a JSON object");
  for (const auto& [bone, value] : bones.items()) {
    const std::string role = options.vrm_version == "0" ? vrm0_to_vrm1(bone) : bone;
    if (!is_humanoid_role(role) || m.role(role)) continue;  // unknown (newer spec) or set by the mapping file
    if (!value.is_string()) return make_error("VRM human bones: /{}: expected a joint name", bone);
    const auto joint = m.skeleton.find(value.get<std::string>());
    if (!joint) return make_error("VRM human bones: /{}: no joint named '{}'", bone, value.get<std::string>());
    if (!m.used.contains(*joint)) m.assign(role, *joint);
  }
  return {};
}

// ---- Mapping file ------------------------------------------------------------------------

Status apply_mapping_file(Matcher& m, const std::string& path, std::set<std::string>& unmapped) {
  std::ifstream file(path);
  if (!file) return make_error("{}: cannot open humanoid mapping file", path);
  std::stringstream text;
  text << file.rdbuf();
  const nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, false);
  if (doc.is_discarded()) return make_error("{}: not valid JSON", path);
  if (!doc.is_object()) return make_error("{}: expected a JSON object of role -> joint name", path);
  for (const auto& [role, value] : doc.items()) {
    if (!is_humanoid_role(role)) return make_error("{}: /{}: unknown humanoid role", path, role);
    if (value.is_null()) {
      unmapped.insert(role);
      continue;
    }
    if (!value.is_string()) return make_error("{}: /{}: expected a joint name or null", path, role);
    const auto joint = m.skeleton.find(value.get<std::string>());
    if (!joint) return make_error("{}: /{}: no joint named '{}'", path, role, value.get<std::string>());
    if (m.used.contains(*joint))
      return make_error("{}: /{}: joint '{}' already has another role", path, role, value.get<std::string>());
    m.assign(role, *joint);
  }
  return {};
}

}  // namespace

JointNameParts parse_joint_name(std::string_view name) {
  std::vector<std::string> tokens = tokenize(name);
  JointNameParts parts;
  // Leading rig prefixes ("Bip01", "J_Bip_C_", "DEF-", "mixamorig_"), then the side.
  size_t first = 0;
  while (first < tokens.size() && (kPrefixNoise.contains(tokens[first]) || is_digits(tokens[first]))) ++first;
  tokens.erase(tokens.begin(), tokens.begin() + static_cast<std::ptrdiff_t>(first));
  auto take_side = [&](size_t i) {
    parts.side = side_of(tokens[i]);
    tokens.erase(tokens.begin() + static_cast<std::ptrdiff_t>(i));
  };
  if (!tokens.empty()) {
    if (side_of(tokens.front()) != JointNameParts::kNone) {
      take_side(0);
    } else if (side_of(tokens.back()) != JointNameParts::kNone) {
      take_side(tokens.size() - 1);
    } else {
      // Glued words: "lefthand", "handright".
      for (auto [word, side] : {std::pair{"left"sv, JointNameParts::kLeft}, {"right"sv, JointNameParts::kRight}}) {
        if (tokens.front().size() > word.size() && tokens.front().starts_with(word)) {
          parts.side = side;
          tokens.front().erase(0, word.size());
          break;
        }
        if (tokens.back().size() > word.size() && tokens.back().ends_with(word)) {
          parts.side = side;
          tokens.back().erase(tokens.back().size() - word.size());
          break;
        }
      }
      if (parts.side == JointNameParts::kNone) {
        for (size_t i = 1; i + 1 < tokens.size(); ++i)
          if (side_of(tokens[i]) != JointNameParts::kNone) { take_side(i); break; }
      }
    }
  }
  for (const std::string& t : tokens) {
    if (kTerminal.contains(t)) parts.terminal = true;
    parts.body += t;
  }
  return parts;
}

HumanoidOptions humanoid_options_from_extras(const std::map<std::string, std::string>& extras) {
  HumanoidOptions options;
  if (auto it = extras.find("vrm_human_bones"); it != extras.end()) options.vrm_human_bones_json = it->second;
  if (auto it = extras.find("vrm_version"); it != extras.end()) options.vrm_version = it->second;
  if (auto it = extras.find("vrm_humanoid"); it != extras.end()) options.vrm_extension_json = it->second;
  return options;
}

std::optional<int> HumanoidMapping::joint(std::string_view role) const {
  auto it = roles.find(std::string(role));
  if (it == roles.end()) return std::nullopt;
  return it->second;
}

std::span<const std::string_view> humanoid_role_names() { return kRoles; }
std::span<const std::string_view> humanoid_required_roles() { return kRequired; }

bool is_humanoid_role(std::string_view role) {
  return std::find(kRoles.begin(), kRoles.end(), role) != kRoles.end();
}

std::string humanoid_mirror_role(std::string_view role) {
  if (role.starts_with("left")) return "right" + std::string(role.substr(4));
  if (role.starts_with("right")) return "left" + std::string(role.substr(5));
  return std::string(role);
}

std::vector<std::string> humanoid_bone_end_roles(std::string_view role) {
  // The mid-line chain points up it; the limb and finger chains point down them.
  static const std::map<std::string_view, std::vector<std::string_view>> kCentre = {
      {"hips", {"spine", "chest", "upperChest", "neck", "head"}},
      {"spine", {"chest", "upperChest", "neck", "head"}},
      {"chest", {"upperChest", "neck", "head"}},
      {"upperChest", {"neck", "head"}},
      {"neck", {"head"}}};
  static const std::map<std::string_view, std::vector<std::string_view>> kSided = {
      {"UpperLeg", {"LowerLeg", "Foot"}}, {"LowerLeg", {"Foot"}}, {"Foot", {"Toes"}},
      {"Shoulder", {"UpperArm"}}, {"UpperArm", {"LowerArm"}}, {"LowerArm", {"Hand"}},
      {"Hand", {"MiddleProximal", "IndexProximal", "RingProximal", "LittleProximal"}},
      {"ThumbMetacarpal", {"ThumbProximal", "ThumbDistal"}}, {"ThumbProximal", {"ThumbDistal"}},
      {"IndexProximal", {"IndexIntermediate", "IndexDistal"}}, {"IndexIntermediate", {"IndexDistal"}},
      {"MiddleProximal", {"MiddleIntermediate", "MiddleDistal"}}, {"MiddleIntermediate", {"MiddleDistal"}},
      {"RingProximal", {"RingIntermediate", "RingDistal"}}, {"RingIntermediate", {"RingDistal"}},
      {"LittleProximal", {"LittleIntermediate", "LittleDistal"}}, {"LittleIntermediate", {"LittleDistal"}}};
  std::vector<std::string> out;
  if (auto it = kCentre.find(role); it != kCentre.end()) {
    for (std::string_view end : it->second) out.emplace_back(end);
    return out;
  }
  const std::string_view side = role.starts_with("left") ? "left"sv : role.starts_with("right") ? "right"sv : ""sv;
  if (side.empty()) return out;
  if (auto it = kSided.find(role.substr(side.size())); it != kSided.end())
    for (std::string_view end : it->second) out.push_back(std::string(side) + std::string(end));
  return out;
}

Result<HumanoidMapping> map_humanoid(const Skeleton& skeleton, const HumanoidOptions& options) {
  if (Status s = skeleton.validate(); !s) return s.error();
  Matcher m(skeleton);
  HumanoidMapping mapping;
  std::set<std::string> unmapped;
  // The mapping file goes first so the other sources only fill the roles it leaves out.
  if (!options.mapping_file.empty()) {
    if (Status s = apply_mapping_file(m, options.mapping_file, unmapped); !s) return s.error();
  }
  if (!options.vrm_human_bones_json.empty()) {
    if (Status s = match_vrm_resolved(m, options); !s) return s.error();
    mapping.source = "vrm";
  } else if (!options.vrm_extension_json.empty()) {
    if (Status s = match_vrm(m, options); !s) return s.error();
    mapping.source = "vrm";
  } else {
    match_names(m);
    mapping.source = "names";
  }
  if (!options.mapping_file.empty()) mapping.source += "+mapping file";
  for (const std::string& role : unmapped) m.roles.erase(role);
  mapping.roles = std::move(m.roles);
  for (std::string_view role : kRoles) {
    if (mapping.roles.contains(std::string(role))) continue;
    const bool required = std::find(kRequired.begin(), kRequired.end(), role) != kRequired.end();
    (required ? mapping.missing_required : mapping.missing_optional).emplace_back(role);
  }
  return mapping;
}

Skeleton role_named_skeleton(const Skeleton& skeleton, const HumanoidMapping& mapping) {
  Skeleton out = skeleton;
  std::map<int, std::string> role_of;
  for (const auto& [role, joint] : mapping.roles) role_of[joint] = role;
  std::vector<std::string> sided_role(out.size());  // nearest sided role at or above each joint
  std::map<std::string, int> helpers;                // per sided role: joints named after it so far
  for (size_t j = 0; j < out.size(); ++j) {
    const int parent = out.parents[j];
    if (parent >= 0) sided_role[j] = sided_role[size_t(parent)];
    if (auto it = role_of.find(int(j)); it != role_of.end()) {
      out.joint_names[j] = it->second;
      sided_role[j] = humanoid_mirror_role(it->second) != it->second ? it->second : "";
      continue;
    }
    if (!sided_role[j].empty()) out.joint_names[j] = fmt::format("{}_end{}", sided_role[j], ++helpers[sided_role[j]]);
    else if (is_humanoid_role(out.joint_names[j])) out.joint_names[j] += "_unmapped";
  }
  return out;
}

Status check_names_keep_roles(const Skeleton& named, const HumanoidMapping& mapping, const std::string& who) {
  auto by_names = map_humanoid(named);
  if (!by_names) return make_error("{}: {}", who, by_names.error().message);
  for (const auto& [role, joint] : mapping.roles)
    if (by_names->joint(role) != joint)
      return make_error("{}: role '{}' (joint {}) is not found again by name once renamed", who, role, joint);
  for (const auto& [role, joint] : by_names->roles)
    if (!mapping.joint(role))
      return make_error("{}: joint '{}' would take the role '{}' by its name once renamed", who, named.joint_names[size_t(joint)], role);
  return {};
}

}  // namespace dx
