#pragma once
// Scenario files (content/scenarios/*.json): where the trainer stands, the cameras, the lights,
// the named objects it can point at and the training sequences it performs. Format in
// docs/content.md and docs/scenarios.md.
//
// Loading is strict: a missing required key, a wrong type or range, or an unknown key is an
// error naming the file and the JSON path ("default.json: /objects/3/transform/position:
// expected 3 numbers"), so a typo never silently falls back to a default. save_scenario writes
// every field, each float in its shortest round-trip form: load(save(s)) == s.
#include <optional>
#include <string>
#include <vector>

#include "deixis/asset/arm_limits.hpp"
#include "deixis/core/error.hpp"
#include "deixis/core/math.hpp"

namespace dx {

// Position, Euler rotation in degrees and scale; matrix() = T * Rz * Ry * Rx * S (the rotation
// turns about X first, then Y, then Z, all about the parent's fixed axes).
struct ScenarioTransform {
  glm::vec3 position{0.0f};
  glm::vec3 rotation_deg{0.0f};
  glm::vec3 scale{1.0f};

  glm::quat rotation() const;
  glm::mat4 matrix() const;
  bool operator==(const ScenarioTransform&) const = default;
};

struct ScenarioCharacter {
  std::string model;             // .glb/.gltf/.vrm path, relative to the scenario file's folder
  std::string humanoid_mapping;  // optional humanoid mapping file (same relative rule), "" for none
  ScenarioTransform transform;   // placement of the character's root in the room
  // Its arm limits for the final IK where they differ from the humanoid table (docs/ik.md);
  // none: the table.
  std::optional<CharacterArmLimits> ik_limits;
  bool operator==(const ScenarioCharacter&) const = default;
};

struct ScenarioCamera {
  std::string name;
  glm::vec3 position{0.0f, 1.6f, 3.0f};
  glm::vec3 target{0.0f, 1.0f, 0.0f};
  float fov_deg = 50.0f;  // vertical field of view
  bool operator==(const ScenarioCamera&) const = default;
};

struct ScenarioLights {
  glm::vec3 key_direction{-0.4f, -1.0f, -0.6f};  // direction the key light travels (normalised on load)
  glm::vec3 key_color{1.0f};
  float key_intensity = 3.0f;
  glm::vec3 sky_color{0.6f, 0.7f, 0.85f};      // hemisphere ambient, from above
  glm::vec3 ground_color{0.3f, 0.27f, 0.24f};  // hemisphere ambient, from below
  float ambient_intensity = 0.6f;
  bool operator==(const ScenarioLights&) const = default;
};

enum class ScenarioShape { kBox, kSphere, kCylinder, kCone, kMesh };
const char* scenario_shape_name(ScenarioShape shape);

// A primitive fills the box `size` (full extents, object space) centred on the object origin:
// a sphere/ellipsoid of diameters size, a cylinder or cone along +Y of height size.y and
// diameters size.x/size.z (the cone's apex up). A mesh is a glTF file drawn in object space.
struct ScenarioObject {
  std::string name;                       // unique: what the trainer is asked to point at
  ScenarioShape shape = ScenarioShape::kBox;
  glm::vec3 size{1.0f};                   // primitives only
  std::string mesh;                       // kMesh only: glTF path, relative to the scenario file
  ScenarioTransform transform;
  glm::vec4 color{0.8f, 0.8f, 0.8f, 1.0f};  // base colour factor (linear RGBA)
  std::optional<glm::vec3> anchor;        // object-space point the trainer points at; centre when unset
  bool selectable = true;                 // false: scenery (floor, walls) that is never a target

  glm::vec3 anchor_local() const { return anchor.value_or(glm::vec3(0.0f)); }
  glm::vec3 anchor_world() const;         // anchor through the object's transform
  bool operator==(const ScenarioObject&) const = default;
};

// One step of a training sequence. Which fields count depends on the type (docs/scenarios.md):
//   point           object (a selectable object); seconds: how long the stroke posture is held
//   caption         text shown from this step on ("" clears it); takes no time
//   hold            seconds (> 0) of standing still
//   wait_click      waits for a click in the app; seconds: how long an offscreen render waits
//   look_at_camera  seconds (> 0) of looking at the camera
//   camera          camera: the scenario camera cut to; takes no time
enum class SequenceStepType { kPoint, kCaption, kHold, kWaitClick, kLookAtCamera, kCamera };
const char* sequence_step_type_name(SequenceStepType type);

struct SequenceStep {
  SequenceStepType type = SequenceStepType::kHold;
  std::string object;   // point
  std::string text;     // caption
  std::string camera;   // camera
  float seconds = 0.0f;  // hold, look_at_camera (> 0); point, wait_click (>= 0)
  bool operator==(const SequenceStep&) const = default;
};

struct ScenarioSequence {
  std::string name;  // unique among the scenario's sequences
  std::vector<SequenceStep> steps;  // at least one
  bool operator==(const ScenarioSequence&) const = default;
};

struct Scenario {
  std::string source_path;  // the file it was loaded from ("" when built in code); not saved
  std::string name;
  std::string description;
  ScenarioCharacter character;
  std::vector<ScenarioCamera> cameras;  // at least one; "default" is the one tools start with
  ScenarioLights lights;
  std::vector<ScenarioObject> objects;
  std::vector<ScenarioSequence> sequences;

  const ScenarioCamera* camera(const std::string& name) const;
  const ScenarioObject* object(const std::string& name) const;
  const ScenarioSequence* sequence(const std::string& name) const;
  // A path from the file (character model, mesh) made usable: relative paths are taken from the
  // scenario file's folder; absolute paths and scenarios without a source stay as they are.
  std::string resolve(const std::string& path) const;
  // Checks what the loader checks (unique names, positive sizes, ranges, steps naming existing
  // objects and cameras); errors name the path.
  Status validate() const;
  bool operator==(const Scenario& other) const;  // all fields except source_path
};

// Parses the file, then checks its paths (check_scenario_paths).
Result<Scenario> load_scenario(const std::string& path);
// Every file a scenario names (character model, humanoid mapping, mesh objects) is relative
// and lies inside the content folder of scenario.source_path (content_root.hpp): a scenario
// from elsewhere cannot make the tool read files outside it. The error names the JSON path.
Status check_scenario_paths(const Scenario& scenario);
// Parses scenario JSON text; `source` names it in errors and is kept as source_path.
Result<Scenario> parse_scenario(const std::string& text, const std::string& source);
std::string scenario_to_json(const Scenario& scenario);
// Validates, then writes a temporary file beside `path` and renames it over `path`: on any
// failure the file at `path` is left as it was.
Status save_scenario(const std::string& path, const Scenario& scenario);

}  // namespace dx
