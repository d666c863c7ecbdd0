// Scenario files: the default room, load/save round trips, and validation errors that name the
// JSON path.
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "deixis/asset/scenario.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kDefault = std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json";

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(Scenario, DefaultRoomHasObjectsAllAroundTheTrainer) {
  auto s = dx::load_scenario(kDefault);
  ASSERT_TRUE(s.ok()) << s.error().message;
  std::vector<const dx::ScenarioObject*> targets;
  for (const auto& o : s->objects)
    if (o.selectable) targets.push_back(&o);
  ASSERT_GE(targets.size(), 6u);
  float min_y = 1e9f, max_y = -1e9f;
  bool left = false, right = false, behind = false, front = false, reachable = false, far = false;
  const glm::vec3 shoulders[] = {{0.175f, 1.43f, 0.0f}, {-0.175f, 1.43f, 0.0f}};
  for (const auto* o : targets) {
    const glm::vec3 a = o->anchor_world();
    min_y = std::min(min_y, a.y);
    max_y = std::max(max_y, a.y);
    left |= a.x > 0.3f;   // the trainer's left is +X
    right |= a.x < -0.3f;
    behind |= a.z < -0.3f;
    front |= a.z > 0.3f;
    float d = 1e9f;
    for (const auto& sh : shoulders) d = std::min(d, glm::length(a - sh));
    reachable |= d < 0.75f;
    far |= d > 2.0f;
  }
  EXPECT_LT(min_y, 0.6f);
  EXPECT_GT(max_y, 2.0f);
  EXPECT_TRUE(left && right && behind && front);
  EXPECT_TRUE(reachable) << "nothing within arm's reach";
  EXPECT_TRUE(far) << "nothing across the room";

  const dx::ScenarioCamera* cam = s->camera("default");
  ASSERT_NE(cam, nullptr);
  EXPECT_GT(cam->position.z, 1.5f);  // in front of the trainer, looking back at it
  EXPECT_LT(glm::length(cam->target - glm::vec3(0, 1, 0)), 1.0f);
  EXPECT_GE(s->cameras.size(), 2u);
  EXPECT_TRUE(fs::exists(s->resolve(s->character.model))) << s->resolve(s->character.model);
  EXPECT_EQ(fs::path(s->resolve(s->character.model)).filename(), "trainer.glb");
  EXPECT_NEAR(glm::length(s->lights.key_direction), 1.0f, 1e-5f);
}

TEST(Scenario, EveryContentScenarioLoads) {
  for (const auto& e : fs::directory_iterator(fs::path(DEIXIS_SOURCE_DIR) / "content" / "scenarios")) {
    if (e.path().extension() != ".json") continue;
    auto s = dx::load_scenario(e.path().string());
    EXPECT_TRUE(s.ok()) << s.error().message;
  }
}

TEST(Scenario, DefaultRoundTripsThroughSave) {
  auto s = dx::load_scenario(kDefault);
  ASSERT_TRUE(s.ok()) << s.error().message;
  const std::string out = std::string(DEIXIS_TEST_BINARY_DIR) + "/default_roundtrip.json";
  ASSERT_TRUE(dx::save_scenario(out, *s).ok());
  // Parsed, not loaded: the copy's relative paths lead nowhere from the build folder.
  std::ifstream saved(out);
  auto again = dx::parse_scenario(std::string(std::istreambuf_iterator<char>(saved), {}), out);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_TRUE(*again == *s);
  EXPECT_EQ(dx::scenario_to_json(*again), read_text(out));  // saving is stable
}

dx::Scenario every_feature() {
  dx::Scenario s;
  s.name = "all";
  s.description = "every field, odd floats";
  s.character.model = "robot.glb";
  s.character.humanoid_mapping = "robot_roles.json";
  s.character.transform = {{0.1f, 0.0f, -1.0f / 3.0f}, {0.0f, 180.0f, 0.0f}, {1.0f, 1.0f, 1.0f}};
  s.cameras.push_back({"default", {0, 1.6f, 3}, {0, 1, 0}, 47.5f});
  s.cameras.push_back({"top", {0.3f, 5, 0.1f}, {0, 0, 0}, 90});
  s.lights.key_direction = glm::normalize(glm::vec3(1, -2, 0.5f));
  s.lights.key_color = {1, 0.5f, 0.25f};
  s.lights.key_intensity = 7;
  s.lights.sky_color = {0.1f, 0.2f, 0.3f};
  s.lights.ground_color = {0.01f, 0.02f, 0.03f};
  s.lights.ambient_intensity = 0.123456789f;
  const dx::ScenarioShape shapes[] = {dx::ScenarioShape::kBox, dx::ScenarioShape::kSphere,
                                      dx::ScenarioShape::kCylinder, dx::ScenarioShape::kCone};
  for (int i = 0; i < 4; ++i) {
    dx::ScenarioObject o;
    o.name = std::string("obj") + dx::scenario_shape_name(shapes[i]);
    o.shape = shapes[i];
    o.size = {0.1f * (i + 1), 0.7f, 1e-3f};
    o.transform = {{i * 0.37f, 1.1f, -2.0f}, {10.0f * i, -33.3f, 5.0f}, {1.0f, 2.0f, 0.5f}};
    o.color = {0.2f, 0.4f, 0.6f, 0.8f};
    if (i % 2) o.anchor = glm::vec3(0.0f, 0.35f, 0.0f);
    o.selectable = i != 3;
    s.objects.push_back(o);
  }
  dx::ScenarioObject mesh;
  mesh.name = "pump";
  mesh.shape = dx::ScenarioShape::kMesh;
  mesh.mesh = "meshes/pump.glb";
  mesh.anchor = glm::vec3(0.1f, 0.2f, 0.3f);
  s.objects.push_back(mesh);
  return s;
}

TEST(Scenario, EveryFieldRoundTrips) {
  const dx::Scenario s = every_feature();
  auto parsed = dx::parse_scenario(dx::scenario_to_json(s), "memory");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_TRUE(*parsed == s) << dx::scenario_to_json(*parsed);
  EXPECT_EQ(parsed->objects[4].mesh, "meshes/pump.glb");
  EXPECT_FALSE(parsed->objects[0].anchor.has_value());
  EXPECT_FALSE(parsed->objects[3].selectable);
  EXPECT_EQ(parsed->source_path, "memory");
}

TEST(Scenario, TransformsAndAnchors) {
  dx::ScenarioObject o;
  o.transform.position = {1, 2, 3};
  o.transform.rotation_deg = {0, 90, 0};
  EXPECT_NEAR(glm::length(o.anchor_world() - glm::vec3(1, 2, 3)), 0.0f, 1e-6f);  // default: the centre
  o.anchor = glm::vec3(1, 0, 0);
  EXPECT_NEAR(glm::length(o.anchor_world() - glm::vec3(1, 2, 2)), 0.0f, 1e-5f);  // +X turns to -Z
  // X first, then Y: +Y -> +Z (about X) -> +X (about Y).
  dx::ScenarioTransform t{{0, 0, 0}, {90, 90, 0}, {1, 1, 1}};
  EXPECT_NEAR(glm::length(glm::vec3(t.matrix() * glm::vec4(0, 1, 0, 0)) - glm::vec3(1, 0, 0)), 0.0f, 1e-5f);
  t.scale = {2, 2, 2};
  EXPECT_NEAR(glm::length(glm::vec3(t.matrix() * glm::vec4(0, 1, 0, 0))), 2.0f, 1e-5f);

  dx::Scenario s;
  s.source_path = "content/scenarios/x.json";
  EXPECT_EQ(s.resolve("../characters/a.glb"), "content/characters/a.glb");
  EXPECT_EQ(s.resolve("/abs/b.glb"), "/abs/b.glb");
}

// A minimal valid document, with one edit applied, must fail with this path in the message.
struct BadCase {
  const char* what;
  std::function<void(nlohmann::json&)> edit;
  const char* expected;
};

TEST(Scenario, ValidationErrorsNameTheJsonPath) {
  const nlohmann::json base = nlohmann::json::parse(R"({
    "character": {"model": "t.glb"},
    "cameras": [{"name": "default", "position": [0, 1.6, 3], "target": [0, 1, 0]}],
    "objects": [{"name": "a", "shape": "box", "size": [1, 1, 1]},
                {"name": "b", "shape": "sphere", "size": [1, 1, 1], "transform": {"position": [1, 2, 3]}}]
  })");
  ASSERT_TRUE(dx::parse_scenario(base.dump(), "base.json").ok());
  using J = nlohmann::json;
  const BadCase cases[] = {
      {"2 numbers", [](J& j) { j["objects"][1]["transform"]["position"] = {1, 2}; },
       "bad.json: /objects/1/transform/position: expected 3 numbers"},
      {"string number", [](J& j) { j["objects"][1]["transform"]["position"] = {1, "x", 2}; },
       "/objects/1/transform/position: expected 3 numbers"},
      {"unknown key", [](J& j) { j["objects"][0]["colour"] = {1, 0, 0}; }, "/objects/0/colour: unknown key"},
      {"unknown top key", [](J& j) { j["camera"] = 1; }, "/camera: unknown key"},
      {"shape", [](J& j) { j["objects"][0]["shape"] = "pyramid"; }, "/objects/0/shape: expected"},
      {"duplicate", [](J& j) { j["objects"][1]["name"] = "a"; }, "/objects/1/name: object \"a\" appears twice"},
      {"negative size", [](J& j) { j["objects"][0]["size"] = {1, -1, 1}; }, "/objects/0/size/1"},
      {"mesh path", [](J& j) { j["objects"][0] = {{"name", "m"}, {"shape", "mesh"}}; }, "/objects/0/mesh: missing"},
      {"size on mesh", [](J& j) { j["objects"][0] = {{"name", "m"}, {"shape", "mesh"}, {"mesh", "m.glb"}, {"size", {1, 1, 1}}}; },
       "/objects/0/size"},
      {"colour range", [](J& j) { j["objects"][0]["color"] = {1, 2, 0}; }, "/objects/0/color/1"},
      {"anchor", [](J& j) { j["objects"][0]["anchor"] = "top"; }, "/objects/0/anchor: expected 3 numbers"},
      {"selectable", [](J& j) { j["objects"][0]["selectable"] = 1; }, "/objects/0/selectable"},
      {"fov", [](J& j) { j["cameras"][0]["fov_deg"] = 0; }, "/cameras/0/fov_deg"},
      {"camera target", [](J& j) { j["cameras"][0]["target"] = {0, 1.6, 3}; }, "/cameras/0/target"},
      {"no cameras", [](J& j) { j["cameras"] = J::array(); }, "/cameras: expected a non-empty list"},
      {"no character", [](J& j) { j.erase("character"); }, "/character: missing"},
      {"no model", [](J& j) { j["character"].erase("model"); }, "/character/model: missing"},
      {"zero scale", [](J& j) { j["character"]["transform"] = {{"scale", {1, 0, 1}}}; }, "/character/transform/scale/1"},
      {"light dir", [](J& j) { j["lights"] = {{"key", {{"direction", {0, 0, 0}}}}}; }, "/lights/key/direction"},
      {"light key", [](J& j) { j["lights"] = {{"fill", 1}}; }, "/lights/fill: unknown key"},
      {"objects type", [](J& j) { j["objects"] = 3; }, "/objects: expected a list"},
      {"root type", [](J& j) { j = J::array(); }, "bad.json: /: expected an object"},
  };
  for (const BadCase& c : cases) {
    nlohmann::json doc = base;
    c.edit(doc);
    auto s = dx::parse_scenario(doc.dump(), "bad.json");
    ASSERT_FALSE(s.ok()) << c.what;
    EXPECT_NE(s.error().message.find(c.expected), std::string::npos) << c.what << ": " << s.error().message;
    EXPECT_EQ(s.error().message.find('\n'), std::string::npos);  // one line
  }
}

TEST(Scenario, FileErrors) {
  auto missing = dx::load_scenario("/nonexistent/room.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/room.json"), std::string::npos);
  auto broken = dx::parse_scenario("{\"objects\": [", "broken.json");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find("broken.json: not valid JSON"), std::string::npos);
  auto overflow = dx::parse_scenario("{\"objects\": [1e999]}", "overflow.json");  // throws out_of_range inside
  ASSERT_FALSE(overflow.ok());
  EXPECT_NE(overflow.error().message.find("overflow.json"), std::string::npos);

  dx::Scenario dup = every_feature();
  dup.objects[1].name = dup.objects[0].name;
  const std::string out = std::string(DEIXIS_TEST_BINARY_DIR) + "/dup.json";
  dx::Status saved = dx::save_scenario(out, dup);
  ASSERT_FALSE(saved.ok());
  EXPECT_NE(saved.message().find("appears twice"), std::string::npos);
  EXPECT_FALSE(dx::save_scenario("/nonexistent-dir/x.json", every_feature()).ok());
}

}  // namespace
