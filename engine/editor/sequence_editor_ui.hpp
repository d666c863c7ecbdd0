#pragma once
// The editing half of the Sequence panel in `deixis run --edit` (docs/scenarios.md,
// "Sequences"): new / rename / delete a sequence, the chosen sequence's steps (add, remove, up,
// down) and the chosen step's fields (type; point target from the selectable objects, hold_s;
// caption text; seconds; wait_click's offscreen pause; the camera cut to). Every change is an
// EditSession edit (engine/editor/edit_session_sequences.cpp): undo, redo, the unsaved flag and
// save are the editor's. The Sequence panel (engine/app/sequence_player.cpp) calls draw()
// inside its window through EditorFeature::draw_sequence_editor.
#include <cstddef>
#include <cstdint>
#include <string>

#include "deixis/editor/edit_session.hpp"

namespace dx::editor {

class SequenceEditorUi {
 public:
  // Draws into the current ImGui window. `chosen`: the panel's sequence (Play plays it); a new
  // sequence becomes the chosen one, a deleted one moves the choice to its neighbour.
  void draw(EditSession& session, size_t& chosen);

 private:
  void sequence_buttons(EditSession& session, size_t& chosen);
  void step_list(const ScenarioSequence& sequence);
  void step_buttons(EditSession& session, size_t sequence);
  void step_fields(EditSession& session, size_t sequence);
  void target_field(EditSession& session, size_t sequence, SequenceStep step);
  void camera_field(EditSession& session, size_t sequence, SequenceStep step);
  void caption_field(EditSession& session, size_t sequence, SequenceStep step);
  void seconds_field(EditSession& session, size_t sequence, SequenceStep step);
  void report(const Status& status);
  // A merge key per field gesture (from the item's activation): one undo step per drag or typing.
  uint64_t field_key();

  size_t step_ = 0;                        // the chosen step of the chosen sequence
  size_t buffers_for_ = size_t(-1);        // the sequence the name buffer shows
  int add_type_ = 0;                       // the type Add step adds
  char name_buffer_[128] = "";
  char text_buffer_[512] = "";
  bool name_active_ = false, text_active_ = false;  // being typed in: the buffers are the user's
  std::string message_;                    // the last refused edit, until the next edit succeeds
  uint64_t next_key_ = uint64_t(1) << 40;  // clear of the Editor panel's keys
  uint64_t key_ = 0;
};

}  // namespace dx::editor
