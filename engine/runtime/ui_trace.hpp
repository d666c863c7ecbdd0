// A debug trace of the panels for tests that drive a real window with X input events
// (tests/xinput, docs/CONTRIBUTING.md). With DEIXIS_UI_TRACE=FILE in the environment, lines are
// appended to FILE and flushed at once:
//   rect NAME X0 Y0 X1 Y1   a traced widget's rectangle in window pixels (as X pointer events
//                           count them), whenever it changes; only while the widget is visible
//   event WHAT              an action the UI took ("record start key", "calibrate button")
//   state NAME VALUE        a state, whenever it changes ("vest countdown", "key_R down": what
//                           ImGui sees of a key, so a test knows a release arrived)
// Without the variable nothing is written and each call is one branch. UI thread only.
#pragma once

#include <string>

namespace dx::runtime::ui_trace {

bool enabled();
// Call right after an ImGui item (a button): logs its rectangle when it changed.
void item_rect(const char* name);
void event(const std::string& what);
void state(const char* name, const char* value);

}  // namespace dx::runtime::ui_trace
