#include "deixis/gesture/bvh_export.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace dx {

glm::vec3 euler_zxy_deg(const glm::quat& q) {
  const glm::mat3 m = glm::mat3_cast(glm::normalize(q));  // m[column][row]
  // R = Rz Rx Ry: row 2 = (-cx sy, sx, cx cy), column 1 = (-sz cx, cz cx, sx).
  const float sx = std::clamp(m[1][2], -1.0f, 1.0f);
  const float x = std::asin(sx);
  float y, z;
  if (std::fabs(sx) < 0.99999f) {
    y = std::atan2(-m[0][2], m[2][2]);
    z = std::atan2(-m[1][0], m[1][1]);
  } else {  // gimbal lock: x = +-90 degrees, only z +- y is defined; put it all in z
    y = 0.0f;
    z = std::atan2(m[0][1], m[0][0]);
  }
  return glm::vec3(degrees(z), degrees(x), degrees(y));
}

namespace {

std::string bvh_name(const std::string& name) {
  std::string out = name.empty() ? "joint" : name;
  for (char& c : out)
    if (std::isspace(static_cast<unsigned char>(c)) || c == '{' || c == '}') c = '_';
  return out;
}

void write_joint(std::ostream& out, const Skeleton& s, int joint, int depth, bool first_root, float scale) {
  const std::string indent(size_t(depth), '\t');
  const glm::vec3 offset = s.rest_local[joint].translation * scale;
  out << indent << (s.parents[joint] == Skeleton::kNoParent ? "ROOT " : "JOINT ") << bvh_name(s.joint_names[joint]) << "\n"
      << indent << "{\n"
      << indent << "\tOFFSET " << offset.x << " " << offset.y << " " << offset.z << "\n"
      << indent << "\tCHANNELS "
      << (first_root ? "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation" : "3 Zrotation Xrotation Yrotation")
      << "\n";
  const auto children = s.children(joint);
  for (int child : children) write_joint(out, s, child, depth + 1, false, scale);
  if (children.empty())
    out << indent << "\tEnd Site\n" << indent << "\t{\n" << indent << "\t\tOFFSET 0 0 0\n" << indent << "\t}\n";
  out << indent << "}\n";
}

// Joints in the file's order (depth first from each root): the order of the channels.
void file_order(const Skeleton& s, int joint, std::vector<int>& order) {
  order.push_back(joint);
  for (int child : s.children(joint)) file_order(s, child, order);
}

}  // namespace

Status save_bvh(const std::string& path, const Skeleton& skeleton, const Motion& motion, const BvhExportOptions& options) {
  if (auto status = skeleton.validate(); !status) return make_error("{}: {}", path, status.message());
  if (auto status = motion.validate(skeleton); !status) return make_error("{}: {}", path, status.message());
  std::ostringstream out;
  out.precision(9);
  out << "HIERARCHY\n";
  std::vector<int> order;
  bool first_root = true;
  for (size_t j = 0; j < skeleton.size(); ++j) {
    if (skeleton.parents[j] != Skeleton::kNoParent) continue;
    write_joint(out, skeleton, int(j), 0, first_root, options.scale);
    file_order(skeleton, int(j), order);
    first_root = false;
  }
  out << "MOTION\nFrames: " << motion.frame_count() << "\nFrame Time: " << 1.0 / motion.frame_rate << "\n";
  for (size_t f = 0; f < motion.frame_count(); ++f) {
    const glm::vec3 t = motion.root_translations[f] * options.scale;
    out << t.x << " " << t.y << " " << t.z;
    const auto rotations = motion.frame_rotations(f);
    for (int j : order) {
      const glm::vec3 e = euler_zxy_deg(rotations[j]);
      out << " " << e.x << " " << e.y << " " << e.z;
    }
    out << "\n";
  }
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) return make_error("{}: cannot open for writing", path);
  file << out.str();
  file.close();
  if (!file) return make_error("{}: write failed", path);
  return {};
}

}  // namespace dx
