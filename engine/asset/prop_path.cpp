#include "deixis/asset/prop_path.hpp"

#include <filesystem>

#include "deixis/asset/content_root.hpp"
#include "deixis/asset/gltf_import.hpp"

namespace dx {

namespace fs = std::filesystem;

Result<std::string> prop_path_for(const std::string& scenario_file, const std::string& field, const std::string& file) {
  if (file.empty()) return make_error("{}: give the path of a .glb or .gltf file", field);
  const fs::path folder = fs::absolute(scenario_file).parent_path().lexically_normal();
  const fs::path prop = fs::absolute(file).lexically_normal();
  const fs::path relative = prop.lexically_relative(folder);
  // Outside the content folder the loader would refuse the scenario: a scenario folder can be
  // moved or shared as a whole.
  if (relative.empty() || !check_content_path(scenario_file, field, relative.generic_string()))
    return make_error("{} {}: outside the scenario's content folder {}; copy the prop into it (paths are stored "
                      "relative to the scenario file)", field, file, content_root_of(scenario_file));
  if (!fs::is_regular_file(prop)) return make_error("{} {}: no such file", field, file);
  GltfImportOptions options;  // only whether it loads: no animations, no image decoding
  options.load_animations = false;
  options.decode_images = false;
  if (auto loaded = load_gltf(prop.string(), options); !loaded)
    return make_error("{} {}: cannot be loaded as a prop: {}", field, file, loaded.error().message);
  return relative.generic_string();
}

}  // namespace dx
