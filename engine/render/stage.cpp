#include "deixis/render/stage.hpp"

#include <cstdio>
#include <filesystem>

#include "deixis/asset/gltf_import.hpp"

namespace dx::render {

Result<glm::uvec2> parse_size(const std::string& text) {
  unsigned w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%u%c%u%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w == 0 ||
      h == 0 || w > 16384 || h > 16384)
    return make_error("--size {}: expected WIDTHxHEIGHT such as 640x480", text);
  return glm::uvec2(w, h);
}

Camera frame_bounds(const glm::vec3& lo, const glm::vec3& hi, float fov_y_deg) {
  Camera camera;
  camera.fov_y_deg = fov_y_deg;
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float height = std::max(hi.y - lo.y, 0.2f);
  const float width = std::max(hi.x - lo.x, 0.2f);
  const float half_fov = glm::radians(fov_y_deg) * 0.5f;
  // Fit the taller of height and width (at 4:3) with some margin, from a little above.
  const float extent = std::max(height, width * 0.75f) * 0.62f;
  const float distance = extent / std::tan(half_fov) + 0.5f * (hi.z - lo.z);
  camera.target = centre;
  camera.position = centre + glm::vec3(0.25f * distance, 0.22f * distance, distance);
  camera.near_m = std::max(0.01f, distance * 0.02f);
  camera.far_m = distance * 20.0f + 20.0f;
  return camera;
}

void Stage::update(const Renderer& renderer, double time_s) {
  for (auto& character : scene.characters)
    if (character.model >= 0) character.joint_model = animate(renderer.model_info(character.model), time_s);
}

Status Stage::use_camera(const std::string& name) {
  std::string names;
  for (const auto& named : cameras) {
    if (named.name == name) {
      scene.camera = named.camera;
      return {};
    }
    names += (names.empty() ? "" : ", ") + named.name;
  }
  return make_error("--camera {}: no such camera (available: {})", name, names);
}

int Stage::find_object(const std::string& name) const {
  for (size_t i = 0; i < scene.objects.size(); ++i)
    if (scene.objects[i].name == name) return int(i);
  return -1;
}

namespace {

Result<ModelId> load_model(Renderer& renderer, const std::string& path, std::vector<std::string>& warnings) {
  auto model = load_gltf(path);
  if (!model) return model.error();
  auto id = renderer.add_model(*model);
  if (!id) return id.error();
  const auto& info = renderer.model_info(*id);
  warnings.insert(warnings.end(), info.warnings.begin(), info.warnings.end());
  return id;
}

}  // namespace

Result<Stage> load_stage(Renderer& renderer, const StageOptions& options) {
  Stage stage;
  std::string character_path = options.character_path;
  if (!options.scenario_path.empty()) {
    return make_error("{}: scenario files are not supported yet", options.scenario_path);
  }
  if (character_path.empty()) return make_error("no character: give --character FILE or a scenario with one");
  auto id = load_model(renderer, character_path, stage.warnings);
  if (!id) return id.error();
  CharacterDraw character;
  character.model = *id;
  stage.scene.characters.push_back(character);
  const ModelInfo& info = renderer.model_info(*id);
  stage.cameras.push_back({"default", frame_bounds(info.bounds_min, info.bounds_max)});
  stage.scene.camera = stage.cameras.front().camera;
  return stage;
}

}  // namespace dx::render
