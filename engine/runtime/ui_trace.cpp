#include "ui_trace.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>

#include <imgui.h>

namespace dx::runtime::ui_trace {
namespace {

struct Trace {
  std::FILE* file = nullptr;
  std::map<std::string, std::string> last;  // per rect or state name: the line last written

  Trace() {
    const char* path = std::getenv("DEIXIS_UI_TRACE");
    if (path == nullptr || *path == '\0') return;
    file = std::fopen(path, "a");
    if (file == nullptr) std::fprintf(stderr, "deixis: DEIXIS_UI_TRACE=%s: cannot open for appending\n", path);
  }
  ~Trace() {
    if (file != nullptr) std::fclose(file);
  }
  void write(const std::string& line) {
    std::fprintf(file, "%s\n", line.c_str());
    std::fflush(file);  // the test reads the file while the app runs
  }
  void write_if_changed(const std::string& key, const std::string& line) {
    std::string& previous = last[key];
    if (previous == line) return;
    previous = line;
    write(line);
  }
};

Trace& trace() {
  static Trace instance;
  return instance;
}

}  // namespace

bool enabled() { return trace().file != nullptr; }

void item_rect(const char* name) {
  if (!enabled() || !ImGui::IsItemVisible()) return;
  // Clipped to what the panel shows, so the centre is a point a click really reaches.
  const ImDrawList* draw_list = ImGui::GetWindowDrawList();
  const ImVec2 clip_min = draw_list->GetClipRectMin(), clip_max = draw_list->GetClipRectMax();
  const ImVec2 item_min = ImGui::GetItemRectMin(), item_max = ImGui::GetItemRectMax();
  const ImVec2 min(std::max(item_min.x, clip_min.x), std::max(item_min.y, clip_min.y));
  const ImVec2 max(std::min(item_max.x, clip_max.x), std::min(item_max.y, clip_max.y));
  if (min.x >= max.x || min.y >= max.y) return;
  char line[160];
  std::snprintf(line, sizeof(line), "rect %s %.0f %.0f %.0f %.0f", name, min.x, min.y, max.x, max.y);
  trace().write_if_changed(std::string("rect ") + name, line);
}

void event(const std::string& what) {
  if (enabled()) trace().write("event " + what);
}

void state(const char* name, const char* value) {
  if (enabled()) trace().write_if_changed(std::string("state ") + name, std::string("state ") + name + " " + value);
}

}  // namespace dx::runtime::ui_trace
