#include "deixis/render/stage.hpp"

#include <cstdio>
#include <filesystem>

#include "deixis/asset/gltf_import.hpp"
#include "deixis/asset/scenario.hpp"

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


Shape to_shape(ScenarioShape shape) {
  switch (shape) {
    case ScenarioShape::kSphere: return Shape::Sphere;
    case ScenarioShape::kCylinder: return Shape::Cylinder;
    case ScenarioShape::kCone: return Shape::Cone;
    default: return Shape::Box;
  }
}

Status add_scenario(Renderer& renderer, const Scenario& scenario, Stage& stage) {
  stage.scenario_name = scenario.name;
  const ScenarioLights& l = scenario.lights;
  Lighting& lighting = stage.scene.lighting;
  lighting.key_direction = l.key_direction;
  lighting.key_color = l.key_color;
  lighting.key_intensity = l.key_intensity;
  lighting.sky_color = l.sky_color;
  lighting.ground_color = l.ground_color;
  lighting.ambient_intensity = l.ambient_intensity;
  stage.scene.ground = false;  // scenarios bring their own floor
  for (const ScenarioCamera& c : scenario.cameras) {
    Camera camera;
    camera.position = c.position;
    camera.target = c.target;
    camera.fov_y_deg = c.fov_deg;
    stage.cameras.push_back({c.name, camera});
  }
  for (const ScenarioObject& o : scenario.objects) {
    ModelId mesh = -1;
    if (o.shape == ScenarioShape::kMesh) {
      auto id = load_model(renderer, scenario.resolve(o.mesh), stage.warnings);
      if (!id) return id.error();
      mesh = *id;
    }
    stage.scene.objects.push_back(object_draw(o, mesh, renderer));
  }
  return {};
}

}  // namespace

ObjectDraw object_draw(const ScenarioObject& o, ModelId mesh_model, const Renderer& renderer) {
  ObjectDraw draw;
  draw.name = o.name;
  draw.color = o.color;
  draw.selectable = o.selectable;
  draw.anchor = o.anchor_world();
  if (o.shape == ScenarioShape::kMesh && mesh_model >= 0) {
    draw.model = mesh_model;
    draw.transform = o.transform.matrix();
    draw.local_min = renderer.model_info(mesh_model).bounds_min;
    draw.local_max = renderer.model_info(mesh_model).bounds_max;
  } else {
    draw.shape = to_shape(o.shape);
    // Unit shapes scaled to the object's size: the unit cube is then the object's bounds.
    draw.transform = o.transform.matrix() * glm::scale(glm::mat4(1.0f), o.size);
  }
  return draw;
}

Result<Stage> load_stage(Renderer& renderer, const StageOptions& options) {
  Stage stage;
  std::string character_path = options.character_path;
  if (!character_path.empty()) stage.character_mapping = options.character_mapping;
  glm::mat4 character_transform(1.0f);
  if (!options.scenario_path.empty()) {
    auto scenario = load_scenario(options.scenario_path);
    if (!scenario) return scenario.error();
    if (Status s = add_scenario(renderer, *scenario, stage); !s) return s.error();
    if (character_path.empty() && !scenario->character.model.empty()) {
      character_path = scenario->resolve(scenario->character.model);
      if (!scenario->character.humanoid_mapping.empty())
        stage.character_mapping = scenario->resolve(scenario->character.humanoid_mapping);
    }
    character_transform = scenario->character.transform.matrix();
  }
  if (character_path.empty()) return make_error("no character: give --character FILE or a scenario with one");
  auto id = load_model(renderer, character_path, stage.warnings);
  if (!id) return id.error();
  CharacterDraw character;
  character.model = *id;
  character.transform = character_transform;
  stage.scene.characters.push_back(character);
  const ModelInfo& info = renderer.model_info(*id);
  if (stage.cameras.empty()) stage.cameras.push_back({"default", frame_bounds(info.bounds_min, info.bounds_max)});
  stage.scene.camera = stage.cameras.front().camera;
  for (const auto& named : stage.cameras)
    if (named.name == "default") stage.scene.camera = named.camera;
  return stage;
}

}  // namespace dx::render
