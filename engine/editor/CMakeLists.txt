# The scenario editor (`deixis run --edit`, docs/scenarios.md "The editor").
# deixis_editor: the edit model without a window (selection, edit records and their undo
# stack, the handles' ray math, save); tests/editor tests it directly.
if(NOT TARGET deixis_render)
  return()  # the handles' math uses the renderer's camera and picking rays
endif()
add_library(deixis_editor STATIC edit_history.cpp edit_session.cpp edit_session_sequences.cpp gizmo.cpp)
target_link_libraries(deixis_editor PUBLIC deixis_asset deixis_render)
# deixis_editor_ui: the thin ImGui glue inside the running app (panel, handles drawn from 3-D,
# mouse and keys, the world kept in step with the edited scenario).
if(TARGET deixis_runtime)
  add_library(deixis_editor_ui STATIC editor_feature.cpp editor_panel.cpp sequence_editor_ui.cpp)
  target_link_libraries(deixis_editor_ui PUBLIC deixis_editor deixis_runtime)
endif()
