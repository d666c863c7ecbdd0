// Training sequences in scenario files: every step type round trips exactly, the strict loader
// names the JSON path of each mistake, and the default scenario ships its `tour`.
#include <gtest/gtest.h>

#include <algorithm>

#include <functional>

#include <nlohmann/json.hpp>

#include "deixis/asset/scenario.hpp"

namespace dx {
namespace {

Scenario room_with_every_step() {
  Scenario s;
  s.character.model = "t.glb";
  s.lights.key_direction = glm::normalize(s.lights.key_direction);  // as loaded
  s.cameras.push_back({"default", {0, 1.6f, 3}, {0, 1, 0}, 50});
  s.cameras.push_back({"side", {-3, 1.9f, 2.9f}, {0.3f, 1.3f, 0.1f}, 55});
  ScenarioObject a;
  a.name = "valve";
  s.objects.push_back(a);
  ScenarioObject floor;
  floor.name = "floor";
  floor.selectable = false;
  s.objects.push_back(floor);
  ScenarioSequence q;
  q.name = "tour";
  using T = SequenceStepType;
  q.steps = {{T::kCaption, "", "The valve: turn it to close the line", "", 0},
             {T::kPoint, "valve", "", "", 0.35f},
             {T::kHold, "", "", "", 1.0f / 3.0f},
             {T::kWaitClick, "", "", "", 0.5f},
             {T::kLookAtCamera, "", "", "", 1.25f},
             {T::kCamera, "", "", "side", 0},
             {T::kCaption, "", "", "", 0}};
  s.sequences.push_back(q);
  s.sequences.push_back({"short", {{T::kPoint, "valve", "", "", 0}}});
  return s;
}

TEST(SequenceFormat, EveryStepTypeRoundTripsExactly) {
  const Scenario s = room_with_every_step();
  const std::string text = scenario_to_json(s);
  auto parsed = parse_scenario(text, "memory.json");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_TRUE(*parsed == s) << text;
  EXPECT_EQ(scenario_to_json(*parsed), text);  // saving again is stable
  ASSERT_NE(parsed->sequence("tour"), nullptr);
  EXPECT_EQ(parsed->sequence("tour")->steps.size(), 7u);
  EXPECT_EQ(parsed->sequence("nope"), nullptr);
  // Only the keys of each type are written.
  const auto doc = nlohmann::json::parse(text);
  EXPECT_EQ(doc["sequences"][0]["steps"][1], nlohmann::json::parse(R"({"type": "point", "object": "valve", "hold_s": 0.35})"));
  EXPECT_EQ(doc["sequences"][0]["steps"][5], nlohmann::json::parse(R"({"type": "camera", "camera": "side"})"));
}

TEST(SequenceFormat, OptionalKeysTakeTheirDefaults) {
  auto s = parse_scenario(R"({"character": {"model": "t.glb"},
      "cameras": [{"name": "default", "position": [0, 1.6, 3], "target": [0, 1, 0]}],
      "objects": [{"name": "a", "shape": "box", "size": [1, 1, 1]}],
      "sequences": [{"name": "q", "steps": [{"type": "point", "object": "a"}, {"type": "wait_click"}]}]})",
                          "defaults.json");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->sequences[0].steps[0].seconds, 0.0f);  // no hold at the stroke
  EXPECT_EQ(s->sequences[0].steps[1].seconds, 1.0f);  // an offscreen render waits 1 s for the click
  // A file without sequences still loads (older scenarios).
  auto old = parse_scenario(R"({"character": {"model": "t.glb"},
      "cameras": [{"name": "default", "position": [0, 1.6, 3], "target": [0, 1, 0]}], "objects": []})",
                            "old.json");
  ASSERT_TRUE(old.ok()) << old.error().message;
  EXPECT_TRUE(old->sequences.empty());
}

struct BadCase {
  const char* what;
  std::function<void(nlohmann::json&)> edit;
  const char* expected;
};

TEST(SequenceFormat, MistakesNameTheJsonPath) {
  const nlohmann::json base = nlohmann::json::parse(scenario_to_json(room_with_every_step()));
  ASSERT_TRUE(parse_scenario(base.dump(), "base.json").ok());
  using J = nlohmann::json;
  auto step = [](J& j, int i) -> J& { return j["sequences"][0]["steps"][i]; };
  const BadCase cases[] = {
      {"not a list", [](J& j) { j["sequences"] = 1; }, "bad.json: /sequences: expected a list"},
      {"no name", [](J& j) { j["sequences"][0].erase("name"); }, "/sequences/0/name: missing"},
      {"empty name", [](J& j) { j["sequences"][0]["name"] = ""; }, "/sequences/0/name: must not be empty"},
      {"twice", [](J& j) { j["sequences"][1]["name"] = "tour"; }, "/sequences/1/name: sequence \"tour\" appears twice"},
      {"no steps", [](J& j) { j["sequences"][0]["steps"] = J::array(); }, "/sequences/0/steps: expected a non-empty list"},
      {"unknown key", [](J& j) { j["sequences"][0]["loop"] = true; }, "/sequences/0/loop: unknown key"},
      {"no type", [&](J& j) { step(j, 1).erase("type"); }, "/sequences/0/steps/1/type: missing"},
      {"bad type", [&](J& j) { step(j, 1)["type"] = "wave"; }, "/sequences/0/steps/1/type: expected \"point\""},
      {"unknown object", [&](J& j) { step(j, 1)["object"] = "pump"; }, "/sequences/0/steps/1/object: no object \"pump\""},
      {"scenery", [&](J& j) { step(j, 1)["object"] = "floor"; }, "/sequences/0/steps/1/object: \"floor\" is not selectable"},
      {"key of another type", [&](J& j) { step(j, 1)["seconds"] = 2; }, "/sequences/0/steps/1/seconds: unknown key"},
      {"negative hold", [&](J& j) { step(j, 1)["hold_s"] = -1; }, "/sequences/0/steps/1/hold_s: expected a number"},
      {"zero hold step", [&](J& j) { step(j, 2)["seconds"] = 0; }, "/sequences/0/steps/2/seconds: must be more than 0"},
      {"hold without seconds", [&](J& j) { step(j, 2).erase("seconds"); }, "/sequences/0/steps/2/seconds: missing"},
      {"hours", [&](J& j) { step(j, 4)["seconds"] = 7200; }, "/sequences/0/steps/4/seconds: expected a number in [0, 600]"},
      {"unknown camera", [&](J& j) { step(j, 5)["camera"] = "top"; }, "/sequences/0/steps/5/camera: no camera \"top\""},
      {"caption type", [&](J& j) { step(j, 0)["text"] = 3; }, "/sequences/0/steps/0/text: expected a string"},
      {"step not object", [&](J& j) { step(j, 3) = "wait"; }, "/sequences/0/steps/3: expected an object"},
  };
  for (const BadCase& c : cases) {
    nlohmann::json doc = base;
    c.edit(doc);
    auto s = parse_scenario(doc.dump(), "bad.json");
    ASSERT_FALSE(s.ok()) << c.what;
    EXPECT_NE(s.error().message.find(c.expected), std::string::npos) << c.what << ": " << s.error().message;
  }
}

TEST(SequenceFormat, ValidateChecksStepReferences) {
  Scenario s = room_with_every_step();
  s.objects.erase(s.objects.begin());  // the valve the tour points at
  const Status status = s.validate();
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("/sequences/0/steps/1/object: no object \"valve\""), std::string::npos) << status.message();
}

TEST(SequenceFormat, DefaultScenarioShipsATourAroundTheTrainer) {
  auto s = load_scenario(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json");
  ASSERT_TRUE(s.ok()) << s.error().message;
  const ScenarioSequence* tour = s->sequence("tour");
  ASSERT_NE(tour, nullptr);
  // At least three point steps, over objects on both sides of the trainer (its left is +X).
  int points = 0;
  bool left = false, right = false;
  for (const SequenceStep& step : tour->steps) {
    if (step.type != SequenceStepType::kPoint) continue;
    ++points;
    const glm::vec3 anchor = s->object(step.object)->anchor_world();
    left |= anchor.x > 0.2f;
    right |= anchor.x < -0.2f;
  }
  EXPECT_GE(points, 3);
  EXPECT_TRUE(left && right) << "the tour points to one side only";
  EXPECT_TRUE(std::any_of(tour->steps.begin(), tour->steps.end(),
                          [](const SequenceStep& st) { return st.type == SequenceStepType::kLookAtCamera; }))
      << "the tour shows every kind of step a trainer uses: it looks at the viewer too";
}

}  // namespace
}  // namespace dx
