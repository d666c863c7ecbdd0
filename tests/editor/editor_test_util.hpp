#pragma once
// A scratch room for editor tests: a folder in the temporary directory with a deixis-content.txt
// marker (so it is its own content folder), the trainer copied in as a prop, and a small
// scenario saved through the project's writer.
#include <filesystem>
#include <string>

#include "deixis/asset/content_root.hpp"
#include "deixis/asset/scenario.hpp"
#include "support/command.hpp"

namespace dx::test {

inline Scenario small_room() {
  Scenario s;
  s.name = "room";
  s.character.model = std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb";
  s.cameras.push_back({"default", {0.0f, 1.6f, 4.0f}, {0.0f, 1.0f, 0.0f}, 50.0f});
  ScenarioObject floor;
  floor.name = "floor";
  floor.size = {6.0f, 0.02f, 6.0f};
  floor.transform.position = {0.0f, -0.01f, 0.0f};
  floor.selectable = false;
  ScenarioObject pump;
  pump.name = "pump";
  pump.shape = ScenarioShape::kCylinder;
  pump.size = {0.4f, 0.8f, 0.4f};
  pump.transform.position = {1.0f, 0.4f, 0.5f};
  pump.anchor = glm::vec3(0.0f, 0.3f, 0.0f);
  ScenarioObject crate;
  crate.name = "crate";
  crate.size = glm::vec3(0.5f);
  crate.transform.position = {-1.0f, 0.25f, 0.5f};
  crate.transform.rotation_deg = {0.0f, 20.0f, 0.0f};
  s.objects = {floor, pump, crate};
  ScenarioSequence tour{"tour", {SequenceStep{SequenceStepType::kPoint, "pump", "", "", 0.5f}}};
  s.sequences.push_back(tour);
  return s;
}

// <temp>/deixis_editor_test_<name>/room.json (fresh), its own content folder with prop.glb in it.
inline std::filesystem::path make_room(const std::string& name, const Scenario& scenario = small_room()) {
  namespace fs = std::filesystem;
  const fs::path dir = temp_path("deixis_editor_test_", name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / kContentRootMarker) << "content folder of an editor test\n"; }
  fs::copy_file(fs::path(DEIXIS_SOURCE_DIR) / "content/characters/trainer.glb", dir / "prop.glb");
  const fs::path file = dir / "room.json";
  if (Status s = save_scenario(file.string(), scenario); !s) throw std::runtime_error(s.message());
  return file;
}

}  // namespace dx::test
