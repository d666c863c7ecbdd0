#pragma once
// A Stage is what the commands show: a Scene filled from a scenario file and a character,
// with the scenario's named cameras, animated over time. The interactive viewer, `deixis
// render` and `deixis bench render` all build one, so they show the same picture.
#include <string>
#include <vector>

#include "deixis/core/error.hpp"
#include "deixis/render/renderer.hpp"
#include "deixis/render/scene.hpp"

namespace dx {
struct ScenarioObject;  // deixis/asset/scenario.hpp
}  // namespace dx

namespace dx::render {

struct NamedCamera {
  std::string name;
  Camera camera;
};

struct StageOptions {
  std::string scenario_path;   // empty: no scenario (character alone on the ground)
  std::string character_path;  // empty: the scenario's character
  std::string character_mapping;  // with character_path: its humanoid mapping file, "" for none
};

struct Stage {
  Scene scene;
  std::vector<NamedCamera> cameras;        // scenario cameras; never empty after load_stage
  std::vector<std::string> warnings;       // fallbacks taken while loading
  std::string scenario_name;
  // The character's humanoid mapping file: the scenario character's (resolved), or
  // StageOptions::character_mapping with character_path; "" for none. How the runtime finds
  // its roles.
  std::string character_mapping;

  // Plays the character's default animation (see animate()) at `time_s`.
  void update(const Renderer& renderer, double time_s);
  // Selects the camera called `name`; fails listing the available names.
  Status use_camera(const std::string& name);
  // Index of the object called `name`, -1 when none.
  int find_object(const std::string& name) const;
};

Result<Stage> load_stage(Renderer& renderer, const StageOptions& options);

// How a scenario object is drawn: a unit shape scaled to its size, or `mesh_model` (the
// renderer's copy of its glTF file; required for a mesh object). The editor redraws edited
// objects with it.
ObjectDraw object_draw(const ScenarioObject& object, ModelId mesh_model, const Renderer& renderer);

// Parses "WxH" (e.g. 640x480) for --size; each side 1..16384.
Result<glm::uvec2> parse_size(const std::string& text);

// A camera in front of the character (+Z) that frames its bounds.
Camera frame_bounds(const glm::vec3& lo, const glm::vec3& hi, float fov_y_deg = 40.0f);

}  // namespace dx::render
