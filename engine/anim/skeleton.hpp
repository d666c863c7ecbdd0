#pragma once
// Skeleton: joint names, parents and rest-pose local transforms. Joints are stored parents
// first (parents[i] < i), so one forward pass computes model-space transforms.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/core/error.hpp"
#include "deixis/core/math.hpp"

namespace dx {

struct Skeleton {
  static constexpr int kNoParent = -1;

  std::vector<std::string> joint_names;
  std::vector<int> parents;           // kNoParent for roots
  std::vector<Transform> rest_local;  // rest pose, parent space

  size_t size() const { return joint_names.size(); }
  // Index of the joint with this exact name.
  std::optional<int> find(std::string_view name) const;
  // Checks sizes, parent order (parents[i] < i) and unique names.
  Status validate() const;
  // Children of joint `index`, in order.
  std::vector<int> children(int index) const;
};

}  // namespace dx
