#include "deixis/anim/skeleton.hpp"

#include <unordered_set>

namespace dx {

std::optional<int> Skeleton::find(std::string_view name) const {
  for (size_t i = 0; i < joint_names.size(); ++i)
    if (joint_names[i] == name) return static_cast<int>(i);
  return std::nullopt;
}

Status Skeleton::validate() const {
  if (parents.size() != joint_names.size() || rest_local.size() != joint_names.size())
    return make_error("skeleton: {} names, {} parents, {} rest transforms", joint_names.size(),
                      parents.size(), rest_local.size());
  std::unordered_set<std::string_view> seen;
  for (size_t i = 0; i < parents.size(); ++i) {
    if (parents[i] != kNoParent && (parents[i] < 0 || parents[i] >= static_cast<int>(i)))
      return make_error("skeleton: joint '{}' has parent {} that is not before it", joint_names[i],
                        parents[i]);
    if (!seen.insert(joint_names[i]).second)
      return make_error("skeleton: joint name '{}' appears twice", joint_names[i]);
  }
  return {};
}

std::vector<int> Skeleton::children(int index) const {
  std::vector<int> result;
  for (size_t i = 0; i < parents.size(); ++i)
    if (parents[i] == index) result.push_back(static_cast<int>(i));
  return result;
}

}  // namespace dx
