// The edit model: every edit validated like the loader, undone and redone exactly, merged per
// gesture, and saved through the scenario writer.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "deixis/editor/edit_session.hpp"
#include "editor_test_util.hpp"

namespace dx::editor {
namespace {

namespace fs = std::filesystem;
using test::make_room;

constexpr size_t kFloor = 0, kPump = 1, kCrate = 2;
const EditTarget kPumpTarget{EditTarget::Object, kPump};

EditSession open_room(const std::string& name) {
  auto session = EditSession::open(make_room(name).string());
  if (!session) throw std::runtime_error(session.error().message);
  return std::move(*session);
}

TEST(EditSession, MoveUndoRedoRestoresEveryField) {
  EditSession session = open_room("move");
  const Scenario original = session.scenario();
  EXPECT_FALSE(session.dirty());
  ScenarioTransform moved = original.objects[kPump].transform;
  moved.position.x += 0.75f;
  ASSERT_TRUE(session.set_transform(kPumpTarget, moved));
  EXPECT_TRUE(session.dirty());
  EXPECT_EQ(session.scenario().objects[kPump].transform, moved);
  const uint64_t revision = session.revision();
  ASSERT_TRUE(session.undo());
  EXPECT_GT(session.revision(), revision);
  EXPECT_EQ(session.scenario(), original);
  EXPECT_FALSE(session.dirty()) << "undone back to the loaded state";
  ASSERT_TRUE(session.redo());
  EXPECT_EQ(session.scenario().objects[kPump].transform, moved);
  EXPECT_FALSE(session.redo()) << "nothing left to redo";
}

TEST(EditSession, OneGestureIsOneUndoStep) {
  EditSession session = open_room("merge");
  const Scenario original = session.scenario();
  ScenarioTransform t = original.objects[kPump].transform;
  for (int frame = 1; frame <= 5; ++frame) {  // the frames of one drag
    t.position.z = 0.5f + 0.1f * float(frame);
    ASSERT_TRUE(session.set_transform(kPumpTarget, t, /*merge_key=*/7));
  }
  EXPECT_EQ(session.history().undo_depth(), 1u);
  t.position.y = 2.0f;
  ASSERT_TRUE(session.set_transform(kPumpTarget, t, /*merge_key=*/8));  // the next drag
  EXPECT_EQ(session.history().undo_depth(), 2u);
  ASSERT_TRUE(session.undo());
  EXPECT_FLOAT_EQ(session.scenario().objects[kPump].transform.position.z, 1.0f);
  ASSERT_TRUE(session.undo());
  EXPECT_EQ(session.scenario(), original);
}

TEST(EditSession, RenameClashIsRefusedWithTheJsonPathAndChangesNothing) {
  EditSession session = open_room("rename");
  const Scenario original = session.scenario();
  const Status clash = session.rename(kPump, "crate");
  ASSERT_FALSE(clash);
  EXPECT_NE(clash.message().find("/objects/"), std::string::npos) << clash.message();
  EXPECT_NE(clash.message().find("appears twice"), std::string::npos) << clash.message();
  EXPECT_FALSE(session.rename(kPump, ""));
  EXPECT_EQ(session.scenario(), original);
  EXPECT_EQ(session.history().undo_depth(), 0u);
  EXPECT_FALSE(session.dirty());
}

TEST(EditSession, RenameFollowsIntoSequencesOnlyThroughTheLoaderRule) {
  // The tour points at "pump": renaming it would leave the step naming no object.
  EditSession session = open_room("rename_step");
  const Status renamed = session.rename(kPump, "pump2");
  ASSERT_FALSE(renamed);
  EXPECT_NE(renamed.message().find("/sequences/0/steps/0/object"), std::string::npos) << renamed.message();
  ASSERT_TRUE(session.rename(kCrate, "big_crate"));
  EXPECT_EQ(session.scenario().objects[kCrate].name, "big_crate");
}

TEST(EditSession, DuplicateTakesAFreeNameAndTheSelectionUndoRemovesIt) {
  EditSession session = open_room("duplicate");
  auto copy = session.duplicate(kCrate);
  ASSERT_TRUE(copy) << copy.error().message;
  EXPECT_EQ(session.scenario().objects[*copy].name, "crate_2");
  EXPECT_FLOAT_EQ(session.scenario().objects[*copy].transform.position.x, -0.7f);
  EXPECT_EQ(session.selection(), (EditTarget{EditTarget::Object, *copy}));
  auto again = session.duplicate(kCrate);
  ASSERT_TRUE(again);
  EXPECT_EQ(session.scenario().objects[*again].name, "crate_3");
  ASSERT_TRUE(session.undo());
  EXPECT_EQ(session.scenario().objects.size(), 4u);
  EXPECT_EQ(session.selection().kind, EditTarget::None) << "the selected copy is gone";
}

TEST(EditSession, DeleteKeepsTheSelectionOnItsObjectAndUndoPutsItBack) {
  EditSession session = open_room("delete");
  const Scenario original = session.scenario();
  session.select_object(int(kCrate));
  ASSERT_TRUE(session.remove(kFloor));
  EXPECT_EQ(session.selected_object()->name, "crate") << "the crate moved down one place";
  ASSERT_TRUE(session.undo());
  EXPECT_EQ(session.scenario(), original);
  EXPECT_EQ(session.selected_object()->name, "crate");
  ASSERT_TRUE(session.remove(kCrate));
  EXPECT_EQ(session.selection().kind, EditTarget::None);
}

TEST(EditSession, DeleteOfASequenceTargetIsRefused) {
  EditSession session = open_room("delete_target");
  const Status removed = session.remove(kPump);
  ASSERT_FALSE(removed);
  EXPECT_NE(removed.message().find("no object \"pump\""), std::string::npos) << removed.message();
  EXPECT_EQ(session.scenario().objects.size(), 3u);
}

TEST(EditSession, ScenerySelectableToggleIsChecked) {
  EditSession session = open_room("selectable");
  ASSERT_FALSE(session.set_selectable(kPump, false)) << "the tour points at it";
  ASSERT_TRUE(session.set_selectable(kFloor, true));
  EXPECT_TRUE(session.scenario().objects[kFloor].selectable);
  ASSERT_TRUE(session.undo());
  EXPECT_FALSE(session.scenario().objects[kFloor].selectable);
}

TEST(EditSession, AddedPrimitiveStandsOnTheClickedFloorPoint) {
  EditSession session = open_room("add");
  auto added = session.add_primitive(ScenarioShape::kSphere, {0.5f, 0.0f, 1.5f});
  ASSERT_TRUE(added) << added.error().message;
  const ScenarioObject& o = session.scenario().objects[*added];
  EXPECT_EQ(o.name, "sphere");
  EXPECT_EQ(o.shape, ScenarioShape::kSphere);
  EXPECT_FLOAT_EQ(o.transform.position.y - 0.5f * o.size.y, 0.0f) << "its bottom on the floor";
  EXPECT_FLOAT_EQ(o.transform.position.x, 0.5f);
  EXPECT_EQ(session.selected_object(), &o);
}

TEST(EditSession, PropsMustLoadAndStayInTheContentFolder) {
  EditSession session = open_room("props");
  const fs::path dir = fs::path(session.path()).parent_path();
  auto prop = session.add_prop((dir / "prop.glb").string(), {0.0f, 0.0f, 2.0f});
  ASSERT_TRUE(prop) << prop.error().message;
  EXPECT_EQ(session.scenario().objects[*prop].mesh, "prop.glb") << "stored relative to the scenario";
  EXPECT_EQ(session.scenario().objects[*prop].name, "prop");

  const size_t count = session.scenario().objects.size();
  auto missing = session.add_prop((dir / "nothing.glb").string(), {});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no such file"), std::string::npos) << missing.error().message;
  { std::ofstream(dir / "broken.glb") << "not a glb"; }
  auto broken = session.add_prop((dir / "broken.glb").string(), {});
  ASSERT_FALSE(broken);
  EXPECT_NE(broken.error().message.find("cannot be loaded"), std::string::npos) << broken.error().message;
  auto outside = session.add_prop("/etc/hostname", {});
  ASSERT_FALSE(outside);
  EXPECT_NE(outside.error().message.find("outside the scenario's content folder"), std::string::npos);
  EXPECT_EQ(session.scenario().objects.size(), count);
}

TEST(EditSession, TrainerCamerasAndLightsAreUndoable) {
  EditSession session = open_room("trainer");
  const Scenario original = session.scenario();
  ScenarioTransform trainer = original.character.transform;
  trainer.position = {0.5f, 0.0f, -0.5f};
  trainer.rotation_deg.y = 45.0f;
  ASSERT_TRUE(session.set_transform({EditTarget::Trainer, 0}, trainer));
  EXPECT_EQ(session.scenario().character.transform, trainer);
  ASSERT_TRUE(session.save_camera("close_up", {1.0f, 1.5f, 2.0f}, {1.0f, 0.5f, 0.5f}, 40.0f));
  ASSERT_EQ(session.scenario().cameras.size(), 2u);
  ASSERT_TRUE(session.save_camera("default", {0.0f, 2.0f, 5.0f}, {0.0f, 1.0f, 0.0f}, 50.0f));
  ASSERT_EQ(session.scenario().cameras.size(), 2u) << "an existing name is replaced";
  EXPECT_FLOAT_EQ(session.scenario().cameras[0].position.z, 5.0f);
  ScenarioLights lights = original.lights;
  lights.key_intensity = 5.0f;
  ASSERT_TRUE(session.set_lights(lights));
  EXPECT_FALSE(session.save_camera("", {0.0f, 1.0f, 1.0f}, {0.0f, 0.0f, 0.0f}, 40.0f)) << "a camera needs a name";
  EXPECT_EQ(session.history().undo_depth(), 4u);
  while (session.undo()) {
  }
  EXPECT_EQ(session.scenario(), original);
}

size_t arm_limit_field(const std::string& name) {
  const auto fields = arm_limit_fields();
  for (size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == name) return i;
  throw std::runtime_error("no arm limit field " + name);
}

nlohmann::json saved_character(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in).at("character");
}

// The character's arm limits: a field's drag is one undo step, a value the loader refuses is
// refused with its JSON path and changes nothing, only the fields edited are saved, and the
// reset removes the key (the humanoid table); every step undoes back to the loaded room.
TEST(EditSession, ArmLimitsAreCheckedUndoableAndSavedAsTheirJson) {
  EditSession session = open_room("arm_limits");
  const Scenario original = session.scenario();
  ASSERT_FALSE(original.character.ik_limits.has_value());
  const size_t elbow_max = arm_limit_field("elbow_flexion_max_deg"), elbow_min = arm_limit_field("elbow_flexion_min_deg");
  for (float deg : {60.0f, 40.0f, 25.0f}) ASSERT_TRUE(session.set_ik_limit(elbow_max, deg, /*merge_key=*/4));
  EXPECT_EQ(session.history().undo_depth(), 1u) << "one drag, one step";
  ASSERT_TRUE(session.scenario().character.ik_limits.has_value());
  EXPECT_EQ(session.scenario().character.ik_limits->elbow_flexion_max_deg, 25.0f);
  EXPECT_EQ(session.scenario().character.ik_limits->shoulder_swing_max_deg, CharacterArmLimits{}.shoulder_swing_max_deg);

  const Scenario before_refusals = session.scenario();
  Status refused = session.set_ik_limit(elbow_max, 200.0f);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.message().find("/character/ik_limits/elbow_flexion_max_deg: expected a number of degrees in [0, 180]"),
            std::string::npos)
      << refused.message();
  refused = session.set_ik_limit(elbow_min, 30.0f);  // above the maximum of 25
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.message().find("the range is empty (elbow_flexion_min_deg = 30 > elbow_flexion_max_deg = 25)"),
            std::string::npos)
      << refused.message();
  EXPECT_EQ(session.scenario(), before_refusals);
  EXPECT_EQ(session.history().undo_depth(), 1u);

  ASSERT_TRUE(session.set_ik_limits_enabled(false));
  ASSERT_TRUE(session.save());
  EXPECT_EQ(saved_character(session.path())["ik_limits"],
            nlohmann::json::parse(R"({"enabled": false, "elbow_flexion_max_deg": 25.0})"));
  auto reloaded = load_scenario(session.path());
  ASSERT_TRUE(reloaded) << reloaded.error().message;
  EXPECT_EQ(*reloaded, session.scenario());

  ASSERT_TRUE(session.set_ik_limits(std::nullopt));  // the panel's "Humanoid table" reset
  EXPECT_FALSE(session.scenario().character.ik_limits.has_value());
  ASSERT_TRUE(session.save());
  EXPECT_FALSE(saved_character(session.path()).contains("ik_limits"));
  ASSERT_TRUE(session.undo());
  EXPECT_EQ(session.scenario(), *reloaded);
  while (session.undo()) {
  }
  EXPECT_EQ(session.scenario(), original);
}

TEST(EditSession, SaveWritesWhatTheLoaderReadsBack) {
  EditSession session = open_room("save");
  ScenarioTransform t = session.scenario().objects[kCrate].transform;
  t.scale = {1.5f, 1.0f, 0.75f};
  t.rotation_deg.y = 33.3f;
  ASSERT_TRUE(session.set_transform({EditTarget::Object, kCrate}, t));
  ASSERT_TRUE(session.set_anchor(kCrate, glm::vec3(0.1f, 0.2f, 0.3f)));
  ASSERT_TRUE(session.save());
  EXPECT_FALSE(session.dirty());
  auto reloaded = load_scenario(session.path());
  ASSERT_TRUE(reloaded) << reloaded.error().message;
  EXPECT_EQ(*reloaded, session.scenario());
  ASSERT_TRUE(session.undo());
  EXPECT_TRUE(session.dirty()) << "undone past the saved state";
}

TEST(EditSession, SaveAsRewritesRelativePathsForTheNewFolder) {
  EditSession session = open_room("save_as");
  const fs::path dir = fs::path(session.path()).parent_path();
  ASSERT_TRUE(session.add_prop((dir / "prop.glb").string(), {0.0f, 0.0f, 1.0f}));
  fs::create_directories(dir / "rooms");
  const std::string copy = (dir / "rooms/copy.json").string();
  ASSERT_TRUE(session.save_as(copy));
  EXPECT_EQ(session.path(), copy);
  EXPECT_FALSE(session.dirty());
  auto reloaded = load_scenario(copy);
  ASSERT_TRUE(reloaded) << reloaded.error().message;
  EXPECT_EQ(reloaded->objects.back().mesh, "../prop.glb");
  EXPECT_FALSE(session.save_as("/etc/deixis-test-denied/room.json")) << "outside the content folder";
  EXPECT_EQ(session.path(), copy);
}

TEST(EditSession, OpenReportsTheLoadersJsonPath) {
  const fs::path file = make_room("bad_open");
  { std::ofstream(file) << R"({"name": "x", "cameras": [], "objects": [{"name": 3}]})"; }
  auto session = EditSession::open(file.string());
  ASSERT_FALSE(session);
  EXPECT_NE(session.error().message.find(file.string() + ": /"), std::string::npos) << session.error().message;
}

}  // namespace
}  // namespace dx::editor
