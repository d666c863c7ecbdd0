// EditSession's training-sequence edits: validated like the loader, one undo step each (undo
// restores the scenario exactly), and saved so that the loader reads back what was edited.
#include <gtest/gtest.h>

#include <fstream>  // editor_test_util.hpp writes the content marker

#include "deixis/editor/edit_session.hpp"
#include "editor_test_util.hpp"

namespace dx::editor {
namespace {

using test::make_room;

constexpr size_t kTour = 0;

EditSession open_room(const std::string& name) {
  auto session = EditSession::open(make_room(name).string());
  if (!session) throw std::runtime_error(session.error().message);
  return std::move(*session);
}

SequenceStep step_of(SequenceStepType type, std::string object = "", std::string text = "", std::string camera = "",
                     float seconds = 0.0f) {
  return SequenceStep{type, std::move(object), std::move(text), std::move(camera), seconds};
}

// Applies every edit, then undoes them all: the scenario is the loaded one again, field for field.
TEST(SequenceEdits, EveryEditIsOneUndoStepAndUndoRestoresExactly) {
  EditSession session = open_room("seq_undo");
  const Scenario original = session.scenario();
  auto added = session.add_sequence("drill");
  ASSERT_TRUE(added) << added.error().message;
  EXPECT_EQ(session.scenario().sequences[*added].steps.size(), 1u) << "a new sequence holds one step";
  ASSERT_TRUE(session.rename_sequence(*added, "valve drill"));
  ASSERT_TRUE(session.add_step(kTour, 1, step_of(SequenceStepType::kCaption, "", "The pump")));
  ASSERT_TRUE(session.add_step(kTour, 0, step_of(SequenceStepType::kCamera, "", "", "default")));
  ASSERT_TRUE(session.add_step(kTour, 3, step_of(SequenceStepType::kLookAtCamera, "", "", "", 1.5f)));
  ASSERT_TRUE(session.move_step(kTour, 2, +1));
  ASSERT_TRUE(session.set_step(kTour, 1, step_of(SequenceStepType::kPoint, "crate", "", "", 0.25f)));
  ASSERT_TRUE(session.remove_step(kTour, 0));
  ASSERT_TRUE(session.remove_sequence(*added));
  EXPECT_EQ(session.history().undo_depth(), 9u);
  EXPECT_TRUE(session.dirty());
  const Scenario edited = session.scenario();
  const auto& steps = edited.sequences[kTour].steps;
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0], step_of(SequenceStepType::kPoint, "crate", "", "", 0.25f));
  EXPECT_EQ(steps[1].type, SequenceStepType::kLookAtCamera) << "moved down past the caption";
  EXPECT_EQ(steps[2].text, "The pump");
  while (session.undo()) {}
  EXPECT_EQ(session.scenario(), original);
  EXPECT_FALSE(session.dirty()) << "undone back to the loaded state";
  while (session.redo()) {}
  EXPECT_EQ(session.scenario(), edited);
}

TEST(SequenceEdits, SaveThenLoadGivesTheEditedSequencesBack) {
  EditSession session = open_room("seq_save");
  auto added = session.add_sequence(session.free_sequence_name("tour"));
  ASSERT_TRUE(added);
  EXPECT_EQ(session.scenario().sequences[*added].name, "tour_2");
  ASSERT_TRUE(session.set_step(*added, 0, step_of(SequenceStepType::kWaitClick, "", "", "", 0.75f)));
  ASSERT_TRUE(session.add_step(*added, 1, step_of(SequenceStepType::kHold, "", "", "", 1.0f / 3.0f)));
  ASSERT_TRUE(session.add_step(*added, 0, step_of(SequenceStepType::kCaption, "", "Ventil \"A\" - öffnen")));
  ASSERT_TRUE(session.save());
  EXPECT_FALSE(session.dirty());
  auto reloaded = load_scenario(session.path());
  ASSERT_TRUE(reloaded) << reloaded.error().message;
  EXPECT_EQ(*reloaded, session.scenario()) << "the same sequences, steps and seconds (1/3 s exactly)";
}

TEST(SequenceEdits, ChangingAStepsTypeKeepsOnlyTheFieldsTheFileStores) {
  EditSession session = open_room("seq_type");
  SequenceStep st = session.scenario().sequences[kTour].steps[0];  // point at pump, hold 0.5 s
  st.type = SequenceStepType::kCaption;
  st.text = "Look here";
  ASSERT_TRUE(session.set_step(kTour, 0, st));
  EXPECT_EQ(session.scenario().sequences[kTour].steps[0], step_of(SequenceStepType::kCaption, "", "Look here"))
      << "the point step's object and hold are not a caption's";
  ASSERT_TRUE(session.save());
  auto reloaded = load_scenario(session.path());
  ASSERT_TRUE(reloaded) << reloaded.error().message;
  EXPECT_EQ(*reloaded, session.scenario());
}

TEST(SequenceEdits, EditsTheLoaderWouldRefuseAreRefusedWithItsMessageAndChangeNothing) {
  EditSession session = open_room("seq_bad");
  const Scenario original = session.scenario();
  const auto refused = [&](const Status& s, const std::string& says) {
    ASSERT_FALSE(s) << "expected a refusal saying " << says;
    EXPECT_NE(s.message().find(says), std::string::npos) << s.message();
  };
  refused(session.set_step(kTour, 0, step_of(SequenceStepType::kPoint, "floor")), "is not selectable");
  refused(session.set_step(kTour, 0, step_of(SequenceStepType::kPoint, "nothing")), "no object \"nothing\"");
  refused(session.set_step(kTour, 0, step_of(SequenceStepType::kCamera, "", "", "overhead")), "no camera \"overhead\"");
  refused(session.set_step(kTour, 0, step_of(SequenceStepType::kHold, "", "", "", 0.0f)), "/sequences/0/steps/0/seconds");
  refused(session.remove_step(kTour, 0), "/sequences/0/steps");  // its only step
  refused(session.move_step(kTour, 0, -1), "no steps");
  refused(session.add_step(kTour, 5, step_of(SequenceStepType::kHold, "", "", "", 1.0f)), "no place 5");
  refused(session.rename_sequence(kTour, ""), "/sequences/0/name");
  ASSERT_TRUE(session.add_sequence("drill"));
  refused(session.rename_sequence(1, "tour"), "appears twice");
  refused(session.add_sequence("tour").error(), "appears twice");
  ASSERT_TRUE(session.undo());
  EXPECT_EQ(session.scenario(), original);
  EXPECT_FALSE(session.history().can_undo()) << "no refused edit left an undo step";
}

TEST(SequenceEdits, OneFieldGestureMergesIntoOneUndoStep) {
  EditSession session = open_room("seq_merge");
  const Scenario original = session.scenario();
  SequenceStep st = session.scenario().sequences[kTour].steps[0];
  for (int frame = 1; frame <= 4; ++frame) {  // dragging the hold field
    st.seconds = 0.5f + 0.25f * float(frame);
    ASSERT_TRUE(session.set_step(kTour, 0, st, /*merge_key=*/3));
  }
  EXPECT_EQ(session.history().undo_depth(), 1u);
  EXPECT_FLOAT_EQ(session.scenario().sequences[kTour].steps[0].seconds, 1.5f);
  ASSERT_TRUE(session.undo());
  EXPECT_EQ(session.scenario(), original);
}

// The app rebuilds its world and points again on stage_revision(): a caption typed into a step
// must not restart the trainer's gesture each keystroke.
TEST(SequenceEdits, ChangeTheRevisionButNotTheStageRevision) {
  EditSession session = open_room("seq_revision");
  const uint64_t revision = session.revision(), stage = session.stage_revision();
  ASSERT_TRUE(session.add_step(kTour, 1, step_of(SequenceStepType::kCaption, "", "Look")));
  ASSERT_TRUE(session.undo());
  ASSERT_TRUE(session.redo());
  EXPECT_EQ(session.revision(), revision + 3);
  EXPECT_EQ(session.stage_revision(), stage);
  ScenarioTransform moved = session.scenario().objects[1].transform;
  moved.position.x += 0.1f;
  ASSERT_TRUE(session.set_transform({EditTarget::Object, 1}, moved));
  EXPECT_EQ(session.stage_revision(), session.revision()) << "moving an object changes the stage";
}

}  // namespace
}  // namespace dx::editor
