#pragma once
// The scenario editor inside `deixis run --edit` (docs/scenarios.md, "The editor"): the Editor
// panel, the handles drawn over the 3-D view, the mouse and keys, and a Present-phase system
// that rebuilds the world's objects, trainer and lights from the edited scenario. The edits
// themselves are EditSession's (engine/editor/edit_session.hpp); this file is the glue.
//
// In the window the editor owns the 3-D view's mouse (an ImGui window behind the panels):
// left drag on a handle edits, left drag elsewhere orbits, right/middle drag pans, the wheel
// zooms, a click selects (or places, after Place...). Selecting a selectable object still
// makes the trainer point at it (the runtime's Selection resource).
#include <memory>
#include <string>

#include "deixis/core/error.hpp"
#include "deixis/editor/edit_session.hpp"
#include "deixis/editor/sequence_editor_ui.hpp"
#include "deixis/runtime/app.hpp"

namespace dx::editor {

class EditorFeature {
 public:
  // Adds the system, the panel and the close guard to `app`, whose stage was loaded from
  // `session`'s file; the feature must outlive the app's frames.
  static std::unique_ptr<EditorFeature> attach(runtime::App& app, EditSession session);
  ~EditorFeature();
  const EditSession& session() const;
  // The Sequence panel's editing controls, drawn inside the panel's window (`chosen`: its
  // sequence); sequence_editor_ui.hpp.
  void draw_sequence_editor(size_t& chosen);

  struct Impl;

 private:
  explicit EditorFeature(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  SequenceEditorUi sequence_ui_;
};

}  // namespace dx::editor
