// `deixis scenario new|list|add|set|remove|validate FILE ...` and `scenario sequence add|remove|list`,
// `scenario step add|remove` (training sequences): scripted editing of scenario files
// (docs/scenarios.md). Every edit loads the file with the strict loader, applies the change,
// validates the result as the loader would and writes it through save_scenario (a temporary
// file renamed over the original): a bad argument leaves the file byte for byte as it was.
// Exit codes: 0 ok, 1 failed (unknown object, name clash, a prop that does not load, a file the
// loader refuses), 2 bad usage (a malformed number or vector, conflicting options).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "deixis/app/command.hpp"
#include "deixis/asset/gltf_import.hpp"
#include "deixis/asset/prop_path.hpp"
#include "deixis/asset/scenario.hpp"

namespace dx::app {
namespace {

namespace fs = std::filesystem;
using ordered = nlohmann::ordered_json;

// A failure with its exit code: usage errors (2) are told apart from failed edits (1).
struct Failure {
  int code = kExitFailed;
  std::string message;
};
Failure usage(std::string message) { return {kExitUsage, std::move(message)}; }
Failure failed(std::string message) { return {kExitFailed, std::move(message)}; }

int report(const Failure& failure) {
  print_error(failure.message);
  return failure.code;
}

// ---- Arguments ----------------------------------------------------------------------------

// "1,0,2" -> {1, 0, 2}: exactly `count` finite numbers separated by commas.
std::optional<Failure> parse_numbers(const std::string& option, const std::string& text, float* out, size_t count,
                                     const char* example) {
  size_t begin = 0;
  for (size_t i = 0; i < count; ++i) {
    const size_t end = i + 1 < count ? text.find(',', begin) : text.size();
    const std::string field = end == std::string::npos ? "" : text.substr(begin, end - begin);
    char* stop = nullptr;
    const float value = field.empty() ? NAN : std::strtof(field.c_str(), &stop);
    if (field.empty() || *stop != '\0' || !std::isfinite(value))
      return usage(fmt::format("{} '{}': expected {} numbers separated by commas, e.g. {}", option, text, count, example));
    out[i] = value;
    begin = end + 1;
  }
  return std::nullopt;
}

std::optional<Failure> parse_vec3(const std::string& option, const std::string& text, glm::vec3& out) {
  return parse_numbers(option, text, &out.x, 3, "1,0,2");
}

std::optional<Failure> parse_float(const std::string& option, const std::string& text, float& out) {
  return parse_numbers(option, text, &out, 1, "90");
}

// One number (uniform) or three.
std::optional<Failure> parse_scale(const std::string& text, glm::vec3& out) {
  if (text.find(',') != std::string::npos) return parse_vec3("--scale", text, out);
  float uniform = 1.0f;
  if (auto bad = parse_numbers("--scale", text, &uniform, 1, "2 or 1,2,1")) return bad;
  out = glm::vec3(uniform);
  return std::nullopt;
}

// R,G,B or R,G,B,A.
std::optional<Failure> parse_color(const std::string& text, glm::vec4& out) {
  const bool rgba = std::count(text.begin(), text.end(), ',') == 3;
  out.w = 1.0f;
  return parse_numbers("--color", text, &out.x, rgba ? 4 : 3, "0.8,0.1,0.1");
}

std::optional<Failure> parse_shape(const std::string& text, ScenarioShape& out) {
  for (ScenarioShape s : {ScenarioShape::kBox, ScenarioShape::kSphere, ScenarioShape::kCylinder, ScenarioShape::kCone}) {
    if (text == scenario_shape_name(s)) {
      out = s;
      return std::nullopt;
    }
  }
  return usage(fmt::format("--shape '{}': expected box, sphere, cylinder or cone (a glTF prop: --model FILE)", text));
}

// What `add` and `set` may change; each is empty when its option was not given.
struct ObjectEdits {
  std::string model, shape, size, at, yaw, rotation, scale, color, anchor, anchor_world, rename;
  bool selectable = false, not_selectable = false, no_anchor = false;
};

void add_edit_options(CLI::App* command, ObjectEdits& e) {
  command->add_option("--model", e.model, "glTF/GLB prop inside the scenario's folder (stored relative to it)");
  command->add_option("--shape", e.shape, "Primitive: box, sphere, cylinder or cone");
  command->add_option("--size", e.size, "Primitive's full extents X,Y,Z in metres (default 0.3,0.3,0.3)");
  command->add_option("--at", e.at, "Position X,Y,Z in metres (world)");
  command->add_option("--yaw", e.yaw, "Rotation about the vertical axis, degrees");
  command->add_option("--rotation", e.rotation, "Euler rotation RX,RY,RZ in degrees (X first, then Y, then Z)");
  command->add_option("--scale", e.scale, "Scale: S or SX,SY,SZ");
  command->add_option("--color", e.color, "Base colour R,G,B[,A] in 0..1 (linear)");
  command->add_option("--anchor", e.anchor, "Point the trainer points at, X,Y,Z in the object's own space");
  command->add_option("--anchor-world", e.anchor_world, "The same point given in world space (metres)");
  command->add_flag("--no-anchor", e.no_anchor, "Point at the object's centre (clears the anchor)");
  command->add_flag("--selectable", e.selectable, "A target the trainer can be asked to point at");
  command->add_flag("--not-selectable", e.not_selectable, "Scenery, never a target");
}

// ---- Edits --------------------------------------------------------------------------------

std::optional<Failure> apply_shape(const ObjectEdits& e, const std::string& file, ScenarioObject& o) {
  if (!e.model.empty() && !e.shape.empty()) return usage("give --model FILE or --shape NAME, not both");
  if (!e.model.empty()) {
    if (!e.size.empty()) return usage("--size is for primitives; scale a prop with --scale");
    auto relative = prop_path_for(file, "--model", e.model);  // the editor's check too
    if (!relative) return failed(relative.error().message);
    o.shape = ScenarioShape::kMesh;
    o.mesh = *relative;
    return std::nullopt;
  }
  if (!e.shape.empty()) {
    if (auto bad = parse_shape(e.shape, o.shape)) return bad;
    o.mesh.clear();
  }
  if (!e.size.empty()) {
    if (o.shape == ScenarioShape::kMesh) return usage("--size is for primitives; scale a prop with --scale");
    if (auto bad = parse_vec3("--size", e.size, o.size)) return bad;
  }
  return std::nullopt;
}

std::optional<Failure> apply_transform(const ObjectEdits& e, ScenarioTransform& t) {
  if (!e.yaw.empty() && !e.rotation.empty()) return usage("give --yaw or --rotation, not both");
  if (!e.at.empty())
    if (auto bad = parse_vec3("--at", e.at, t.position)) return bad;
  if (!e.yaw.empty())
    if (auto bad = parse_float("--yaw", e.yaw, t.rotation_deg.y)) return bad;
  if (!e.rotation.empty())
    if (auto bad = parse_vec3("--rotation", e.rotation, t.rotation_deg)) return bad;
  if (!e.scale.empty())
    if (auto bad = parse_scale(e.scale, t.scale)) return bad;
  return std::nullopt;
}

// After the transform, so --anchor-world is taken through the object's new placement.
std::optional<Failure> apply_anchor(const ObjectEdits& e, ScenarioObject& o) {
  if (int(!e.anchor.empty()) + int(!e.anchor_world.empty()) + int(e.no_anchor) > 1)
    return usage("give one of --anchor, --anchor-world and --no-anchor");
  glm::vec3 p;
  if (!e.anchor.empty()) {
    if (auto bad = parse_vec3("--anchor", e.anchor, p)) return bad;
    o.anchor = p;
  }
  if (!e.anchor_world.empty()) {
    if (auto bad = parse_vec3("--anchor-world", e.anchor_world, p)) return bad;
    o.anchor = glm::vec3(glm::inverse(o.transform.matrix()) * glm::vec4(p, 1.0f));
  }
  if (e.no_anchor) o.anchor.reset();
  return std::nullopt;
}

std::optional<Failure> apply_edits(const ObjectEdits& e, const std::string& file, ScenarioObject& o) {
  if (e.selectable && e.not_selectable) return usage("give --selectable or --not-selectable, not both");
  if (auto bad = apply_shape(e, file, o)) return bad;
  if (auto bad = apply_transform(e, o.transform)) return bad;
  if (auto bad = apply_anchor(e, o)) return bad;
  if (!e.color.empty())
    if (auto bad = parse_color(e.color, o.color)) return bad;
  if (e.selectable) o.selectable = true;
  if (e.not_selectable) o.selectable = false;
  return std::nullopt;
}

std::string object_names(const Scenario& s) {
  std::string names;
  for (const ScenarioObject& o : s.objects) names += (names.empty() ? "" : ", ") + o.name;
  return names.empty() ? "none" : names;
}

Result<ScenarioObject*> find_object(Scenario& s, const std::string& name) {
  for (ScenarioObject& o : s.objects)
    if (o.name == name) return &o;
  return make_error("{}: no object '{}' (objects: {})", s.source_path, name, object_names(s));
}

// The sequence steps that point at `name`, as "tour step 2" (for messages).
std::vector<std::string> steps_pointing_at(const Scenario& s, const std::string& name) {
  std::vector<std::string> uses;
  for (const ScenarioSequence& q : s.sequences)
    for (size_t i = 0; i < q.steps.size(); ++i)
      if (q.steps[i].type == SequenceStepType::kPoint && q.steps[i].object == name)
        uses.push_back(fmt::format("sequence '{}' step {}", q.name, i));
  return uses;
}

std::optional<Failure> rename_object(Scenario& s, ScenarioObject& o, const std::string& new_name) {
  if (new_name.empty()) return usage("--rename: the new name must not be empty");
  if (new_name != o.name && s.object(new_name))
    return failed(fmt::format("{}: --rename {}: an object of that name exists already", s.source_path, new_name));
  for (ScenarioSequence& q : s.sequences)
    for (SequenceStep& step : q.steps)
      if (step.type == SequenceStepType::kPoint && step.object == o.name) step.object = new_name;
  o.name = new_name;
  return std::nullopt;
}

// ---- Output -------------------------------------------------------------------------------

double shortest(float v) { return std::stod(fmt::format("{}", v)); }
ordered vec_json(const glm::vec3& v) { return ordered::array({shortest(v.x), shortest(v.y), shortest(v.z)}); }

ordered object_json(const ScenarioObject& o) {
  ordered j;
  j["name"] = o.name;
  if (o.shape == ScenarioShape::kMesh) j["model"] = o.mesh;
  else j["shape"] = scenario_shape_name(o.shape);
  j["position"] = vec_json(o.transform.position);
  j["yaw_deg"] = shortest(o.transform.rotation_deg.y);
  j["selectable"] = o.selectable;
  j["anchor"] = vec_json(o.anchor_world());
  return j;
}

std::string vec_text(const glm::vec3& v) { return fmt::format("{},{},{}", v.x, v.y, v.z); }

void print_object(const ScenarioObject& o, bool json, const char* what) {
  if (json) {
    std::printf("%s\n", object_json(o).dump(2).c_str());
    return;
  }
  std::printf("%s %s: %s at %s, yaw %g deg, anchor %s (world)%s\n", what, o.name.c_str(),
              o.shape == ScenarioShape::kMesh ? o.mesh.c_str() : scenario_shape_name(o.shape),
              vec_text(o.transform.position).c_str(), o.transform.rotation_deg.y, vec_text(o.anchor_world()).c_str(),
              o.selectable ? "" : ", not selectable");
}

// ---- Sequences ----------------------------------------------------------------------------

// The step `step add` (and `sequence add`, for the first step) builds: exactly one of the type
// options; numbers parsed here (malformed: usage), ranges and references checked by the loader.
struct StepEdits {
  std::string point, caption, hold, look_at_camera, camera, hold_s, offscreen_s, at;
  bool wait_click = false;
  CLI::Option* caption_option = nullptr;  // given: a caption step, even with "" (which clears)
};

void add_step_options(CLI::App* command, StepEdits& e) {
  command->add_option("--point", e.point, "A point step: the trainer points at this selectable object");
  e.caption_option = command->add_option("--caption", e.caption, "A caption step: the text shown from here on (\"\" clears)");
  command->add_option("--hold", e.hold, "A hold step: stand still for SECONDS (> 0)");
  command->add_flag("--wait-click", e.wait_click, "A wait_click step: wait for a click or a key (offscreen: --offscreen-s)");
  command->add_option("--look-at-camera", e.look_at_camera, "A look_at_camera step: look at the camera for SECONDS (> 0)");
  command->add_option("--camera", e.camera, "A camera step: cut to this scenario camera");
  command->add_option("--hold-s", e.hold_s, "Point steps: hold the stroke posture SECONDS (default 0)");
  command->add_option("--offscreen-s", e.offscreen_s, "wait_click steps: the pause of an offscreen render (default 1)");
}

// A duration in seconds (its range is the loader's: [0, 600], > 0 where the type needs it).
std::optional<Failure> parse_seconds(const std::string& option, const std::string& text, float& out) {
  char* stop = nullptr;
  out = text.empty() ? NAN : std::strtof(text.c_str(), &stop);
  if (text.empty() || *stop != '\0' || !std::isfinite(out))
    return usage(fmt::format("{} '{}': expected a number of seconds, e.g. 1.5", option, text));
  return std::nullopt;
}

// Exactly one step type; the modifiers only with their type.
std::optional<Failure> build_step(const StepEdits& e, SequenceStep& st) {
  const bool caption = e.caption_option && e.caption_option->count() > 0;
  const int types = int(!e.point.empty()) + int(caption) + int(!e.hold.empty()) + int(e.wait_click) +
                    int(!e.look_at_camera.empty()) + int(!e.camera.empty());
  if (types != 1)
    return usage("give exactly one step: --point NAME, --caption TEXT, --hold S, --wait-click, --look-at-camera S or --camera NAME");
  if (!e.hold_s.empty() && e.point.empty()) return usage("--hold-s is for --point steps");
  if (!e.offscreen_s.empty() && !e.wait_click) return usage("--offscreen-s is for --wait-click steps");
  st = SequenceStep{};
  if (!e.point.empty()) {
    st.type = SequenceStepType::kPoint;
    st.object = e.point;
    if (!e.hold_s.empty()) return parse_seconds("--hold-s", e.hold_s, st.seconds);
  } else if (caption) {
    st.type = SequenceStepType::kCaption;
    st.text = e.caption;
  } else if (!e.hold.empty()) {
    st.type = SequenceStepType::kHold;
    return parse_seconds("--hold", e.hold, st.seconds);
  } else if (e.wait_click) {
    st.type = SequenceStepType::kWaitClick;
    st.seconds = 1.0f;  // the loader's default
    if (!e.offscreen_s.empty()) return parse_seconds("--offscreen-s", e.offscreen_s, st.seconds);
  } else if (!e.look_at_camera.empty()) {
    st.type = SequenceStepType::kLookAtCamera;
    return parse_seconds("--look-at-camera", e.look_at_camera, st.seconds);
  } else {
    st.type = SequenceStepType::kCamera;
    st.camera = e.camera;
  }
  return std::nullopt;
}

// "2" -> 2: a whole number from 0 (malformed: usage).
std::optional<Failure> parse_index(const std::string& option, const std::string& text, size_t& out) {
  char* stop = nullptr;
  const unsigned long long value = text.empty() || text[0] == '-' ? 0 : std::strtoull(text.c_str(), &stop, 10);
  if (text.empty() || text[0] == '-' || *stop != '\0' || value > 100000)
    return usage(fmt::format("{} '{}': expected a step index, 0 or more", option, text));
  out = size_t(value);
  return std::nullopt;
}

std::string sequence_names(const Scenario& s) {
  std::string names;
  for (const ScenarioSequence& q : s.sequences) names += (names.empty() ? "" : ", ") + q.name;
  return names.empty() ? "none" : names;
}

Result<ScenarioSequence*> find_sequence(Scenario& s, const std::string& name) {
  for (ScenarioSequence& q : s.sequences)
    if (q.name == name) return &q;
  return make_error("{}: no sequence '{}' (sequences: {})", s.source_path, name, sequence_names(s));
}

// A step as the file stores it (every key of its type), with its index first.
ordered step_json(const SequenceStep& st, size_t index) {
  ordered j = {{"index", index}, {"type", sequence_step_type_name(st.type)}};
  switch (st.type) {
    case SequenceStepType::kPoint:
      j["object"] = st.object;
      j["hold_s"] = shortest(st.seconds);
      break;
    case SequenceStepType::kCaption: j["text"] = st.text; break;
    case SequenceStepType::kHold:
    case SequenceStepType::kLookAtCamera: j["seconds"] = shortest(st.seconds); break;
    case SequenceStepType::kWaitClick: j["offscreen_s"] = shortest(st.seconds); break;
    case SequenceStepType::kCamera: j["camera"] = st.camera; break;
  }
  return j;
}

ordered sequence_json(const ScenarioSequence& q) {
  ordered steps = ordered::array();
  for (size_t i = 0; i < q.steps.size(); ++i) steps.push_back(step_json(q.steps[i], i));
  return {{"name", q.name}, {"steps", steps}};
}

// "2 point valve_wheel (hold 0.5 s)": one line per step for people.
std::string step_text(const SequenceStep& st, size_t index) {
  const char* type = sequence_step_type_name(st.type);
  switch (st.type) {
    case SequenceStepType::kPoint: return fmt::format("{} {} {} (hold {} s)", index, type, st.object, st.seconds);
    case SequenceStepType::kCaption: return fmt::format("{} {} \"{}\"", index, type, st.text);
    case SequenceStepType::kCamera: return fmt::format("{} {} {}", index, type, st.camera);
    case SequenceStepType::kWaitClick: return fmt::format("{} {} (offscreen {} s)", index, type, st.seconds);
    default: return fmt::format("{} {} {} s", index, type, st.seconds);
  }
}

void print_sequence(const ScenarioSequence& q) {
  std::printf("sequence %s: %zu steps\n", q.name.c_str(), q.steps.size());
  for (size_t i = 0; i < q.steps.size(); ++i) std::printf("  %s\n", step_text(q.steps[i], i).c_str());
}

// ---- Commands -----------------------------------------------------------------------------

struct ScenarioJob {
  std::string file;
  std::string name;              // add: the new object's name; set: the object to change
  std::vector<std::string> names;  // remove
  ObjectEdits edits;
  std::string scenario_name;     // new: the scenario's "name"
  std::string character = "content/characters/trainer.glb";
  bool force = false;
  bool json = false;

  Result<Scenario> load() const { return load_scenario(file); }
  int save(const Scenario& s) const {
    if (Status saved = save_scenario(file, s); !saved) return report(failed(saved.message()));
    return kExitOk;
  }

  int add() const {
    if (edits.model.empty() && edits.shape.empty()) return report(usage("add: give --model FILE or --shape NAME"));
    if (!edits.rename.empty()) return report(usage("add: --rename is for 'set'"));
    auto s = load();
    if (!s) return report(failed(s.error().message));
    if (name.empty()) return report(usage("add: --name must not be empty"));
    if (s->object(name)) return report(failed(fmt::format("{}: an object named '{}' exists already", file, name)));
    ScenarioObject o;
    o.name = name;
    o.size = glm::vec3(0.3f);
    if (auto bad = apply_edits(edits, file, o)) return report(*bad);
    s->objects.push_back(o);
    if (int code = save(*s); code != kExitOk) return code;
    print_object(o, json, "added");
    return kExitOk;
  }

  int set() const {
    auto s = load();
    if (!s) return report(failed(s.error().message));
    auto object = find_object(*s, name);
    if (!object) return report(failed(object.error().message));
    if (auto bad = apply_edits(edits, file, **object)) return report(*bad);
    if (!edits.rename.empty())
      if (auto bad = rename_object(*s, **object, edits.rename)) return report(*bad);
    const ScenarioObject changed = **object;
    if (int code = save(*s); code != kExitOk) return code;
    print_object(changed, json, "changed");
    return kExitOk;
  }

  int remove() const {
    auto s = load();
    if (!s) return report(failed(s.error().message));
    // All names are checked before any is removed, so messages list the file's objects.
    for (const std::string& n : names) {
      if (!s->object(n)) return report(failed(fmt::format("{}: no object '{}' (objects: {})", file, n, object_names(*s))));
      if (auto uses = steps_pointing_at(*s, n); !uses.empty())
        return report(failed(fmt::format("{}: '{}' is pointed at by {}: change or remove that step first", file, n, uses[0])));
    }
    for (const std::string& n : names) std::erase_if(s->objects, [&](const ScenarioObject& o) { return o.name == n; });
    if (int code = save(*s); code != kExitOk) return code;
    if (json) std::printf("%s\n", ordered({{"removed", names}}).dump(2).c_str());
    else
      for (const std::string& n : names) std::printf("removed %s\n", n.c_str());
    return kExitOk;
  }

  int list() const {
    auto s = load();
    if (!s) return report(failed(s.error().message));
    if (json) {
      ordered doc = {{"objects", ordered::array()}, {"sequences", ordered::array()}};
      for (const ScenarioObject& o : s->objects) doc["objects"].push_back(object_json(o));
      for (const ScenarioSequence& q : s->sequences) doc["sequences"].push_back(q.name);
      std::printf("%s\n", doc.dump(2).c_str());
      return kExitOk;
    }
    for (const ScenarioObject& o : s->objects) print_object(o, false, "object");
    for (const ScenarioSequence& q : s->sequences) std::printf("sequence %s: %zu steps\n", q.name.c_str(), q.steps.size());
    return kExitOk;
  }

  int validate() const;
  int create() const;

  // `sequence add|remove|list`, `step add|remove`: name, names and json as above.
  std::string sequence;  // step: the sequence edited
  StepEdits step;        // step add
  StepEdits first_step;  // sequence add (its own options: each command registers its own)
  std::string index;     // step remove: the step; step add: --at
  int sequence_add() const;
  int sequence_remove() const;
  int sequence_list() const;
  int step_add() const;
  int step_remove() const;
};

// A new sequence needs its first step: the format has no empty sequences.
int ScenarioJob::sequence_add() const {
  SequenceStep first;
  if (auto bad = build_step(first_step, first)) return report(*bad);
  auto s = load();
  if (!s) return report(failed(s.error().message));
  if (name.empty()) return report(usage("sequence add: the name must not be empty"));
  if (s->sequence(name)) return report(failed(fmt::format("{}: a sequence named '{}' exists already", file, name)));
  s->sequences.push_back({name, {first}});
  if (int code = save(*s); code != kExitOk) return code;
  if (json) std::printf("%s\n", sequence_json(s->sequences.back()).dump(2).c_str());
  else print_sequence(s->sequences.back());
  return kExitOk;
}

int ScenarioJob::sequence_remove() const {
  auto s = load();
  if (!s) return report(failed(s.error().message));
  for (const std::string& n : names)  // all checked before any is removed
    if (!s->sequence(n)) return report(failed(fmt::format("{}: no sequence '{}' (sequences: {})", file, n, sequence_names(*s))));
  for (const std::string& n : names) std::erase_if(s->sequences, [&](const ScenarioSequence& q) { return q.name == n; });
  if (int code = save(*s); code != kExitOk) return code;
  if (json) std::printf("%s\n", ordered({{"removed", names}}).dump(2).c_str());
  else
    for (const std::string& n : names) std::printf("removed sequence %s\n", n.c_str());
  return kExitOk;
}

// Every sequence with its steps, or the one named.
int ScenarioJob::sequence_list() const {
  auto s = load();
  if (!s) return report(failed(s.error().message));
  std::vector<const ScenarioSequence*> shown;
  for (const ScenarioSequence& q : s->sequences)
    if (name.empty() || q.name == name) shown.push_back(&q);
  if (!name.empty() && shown.empty())
    return report(failed(fmt::format("{}: no sequence '{}' (sequences: {})", file, name, sequence_names(*s))));
  if (json) {
    ordered doc = {{"sequences", ordered::array()}};
    for (const ScenarioSequence* q : shown) doc["sequences"].push_back(sequence_json(*q));
    std::printf("%s\n", doc.dump(2).c_str());
    return kExitOk;
  }
  for (const ScenarioSequence* q : shown) print_sequence(*q);
  return kExitOk;
}

int ScenarioJob::step_add() const {
  SequenceStep st;
  if (auto bad = build_step(step, st)) return report(*bad);
  size_t at = 0;
  if (!index.empty())
    if (auto bad = parse_index("--at", index, at)) return report(*bad);
  auto s = load();
  if (!s) return report(failed(s.error().message));
  auto q = find_sequence(*s, sequence);
  if (!q) return report(failed(q.error().message));
  std::vector<SequenceStep>& steps = (*q)->steps;
  if (index.empty()) at = steps.size();
  if (at > steps.size())
    return report(failed(fmt::format("{}: --at {}: sequence '{}' has {} steps (--at 0 to {})", file, at, sequence,
                                     steps.size(), steps.size())));
  steps.insert(steps.begin() + std::ptrdiff_t(at), st);
  if (int code = save(*s); code != kExitOk) return code;
  if (json) std::printf("%s\n", step_json(st, at).dump(2).c_str());
  else std::printf("added step %s to %s\n", step_text(st, at).c_str(), sequence.c_str());
  return kExitOk;
}

int ScenarioJob::step_remove() const {
  size_t at = 0;
  if (auto bad = parse_index("INDEX", index, at)) return report(*bad);
  auto s = load();
  if (!s) return report(failed(s.error().message));
  auto q = find_sequence(*s, sequence);
  if (!q) return report(failed(q.error().message));
  std::vector<SequenceStep>& steps = (*q)->steps;
  if (at >= steps.size())
    return report(failed(fmt::format("{}: sequence '{}' has no step {} (steps 0 to {})", file, sequence, at, steps.size() - 1)));
  if (steps.size() == 1)
    return report(failed(fmt::format("{}: step {} is the last of sequence '{}' (a sequence has at least one step; "
                                     "remove the sequence with `scenario sequence remove`)", file, at, sequence)));
  const SequenceStep removed = steps[at];
  steps.erase(steps.begin() + std::ptrdiff_t(at));
  if (int code = save(*s); code != kExitOk) return code;
  if (json) std::printf("%s\n", ordered({{"removed", step_json(removed, at)}}).dump(2).c_str());
  else std::printf("removed step %s from %s\n", step_text(removed, at).c_str(), sequence.c_str());
  return kExitOk;
}

// The files a scenario names must exist and load: the loader checks the JSON only.
Status check_files(const Scenario& s) {
  GltfImportOptions options;
  options.load_animations = false;
  options.decode_images = false;
  auto check = [&](const std::string& path, const std::string& where) -> Status {
    const std::string resolved = s.resolve(path);
    if (auto loaded = load_gltf(resolved, options); !loaded)
      return make_error("{}: {}: {} does not load: {}", s.source_path, where, path, loaded.error().message);
    return {};
  };
  if (Status st = check(s.character.model, "/character/model"); !st) return st;
  for (size_t i = 0; i < s.objects.size(); ++i)
    if (s.objects[i].shape == ScenarioShape::kMesh)
      if (Status st = check(s.objects[i].mesh, fmt::format("/objects/{}/mesh", i)); !st) return st;
  return {};
}

int ScenarioJob::validate() const {
  auto s = load();
  Status status = s ? check_files(*s) : Status(s.error());
  if (json) {
    ordered doc = {{"file", file}, {"ok", status.ok()}, {"error", status.ok() ? "" : status.message()}};
    doc["objects"] = s ? s->objects.size() : 0;
    doc["sequences"] = s ? s->sequences.size() : 0;
    std::printf("%s\n", doc.dump(2).c_str());
  } else if (status.ok()) {
    std::printf("%s: ok (%zu objects, %zu sequences)\n", file.c_str(), s->objects.size(), s->sequences.size());
  }
  if (!status.ok()) return report(failed(status.message()));
  return kExitOk;
}

// A room to start from: the trainer at the origin facing +Z, a camera in front, a floor.
int ScenarioJob::create() const {
  if (fs::exists(file) && !force) return report(failed(fmt::format("{}: exists already (--force replaces it)", file)));
  const fs::path character_file = fs::absolute(resolve_content_path(character)).lexically_normal();
  if (!fs::is_regular_file(character_file)) return report(failed(fmt::format("--character {}: no such file", character)));
  Scenario s;
  s.name = scenario_name.empty() ? fs::path(file).stem().string() : scenario_name;
  s.character.model = character_file.lexically_relative(fs::absolute(file).parent_path().lexically_normal()).generic_string();
  s.cameras.push_back({"default", {0.0f, 1.8f, 5.3f}, {0.0f, 1.35f, 0.3f}, 52.0f});
  ScenarioObject floor;
  floor.name = "floor";
  floor.size = {7.0f, 0.02f, 7.0f};
  floor.transform.position = {0.0f, -0.01f, 0.0f};
  floor.color = {0.55f, 0.55f, 0.52f, 1.0f};
  floor.selectable = false;
  s.objects.push_back(floor);
  s.source_path = file;
  if (int code = save(s); code != kExitOk) return code;
  if (json) std::printf("%s\n", ordered({{"created", file}, {"character", s.character.model}}).dump(2).c_str());
  else std::printf("created %s (character %s)\n", file.c_str(), s.character.model.c_str());
  return kExitOk;
}

CLI::App* subcommand(CLI::App* parent, const char* name, const char* what, ScenarioJob& job, int (ScenarioJob::*run)() const,
                     AppContext& context, const std::shared_ptr<ScenarioJob>& keep) {
  CLI::App* command = parent->add_subcommand(name, what);
  command->add_option("FILE", job.file, "Scenario file (.json)")->required();
  command->callback([keep, run, &context] { context.exit_code = ((*keep).*run)(); });
  return command;
}

// `scenario sequence add|remove|list FILE ...` and `scenario step add|remove FILE SEQUENCE ...`.
void setup_sequence_commands(CLI::App* scenario, AppContext& context, const std::shared_ptr<ScenarioJob>& job) {
  CLI::App* sequence = scenario->add_subcommand("sequence", "Training sequences: add, remove, list");
  sequence->require_subcommand(1);
  CLI::App* add = subcommand(sequence, "add", "Add a sequence with its first step", *job, &ScenarioJob::sequence_add, context, job);
  add->add_option("NAME", job->name, "The new sequence's name (unique)")->required();
  add_step_options(add, job->first_step);
  add->add_flag("--json", job->json, "Print the sequence as `sequence list --json` does");
  CLI::App* remove = subcommand(sequence, "remove", "Remove sequences", *job, &ScenarioJob::sequence_remove, context, job);
  remove->add_option("NAME", job->names, "Sequences to remove")->required();
  remove->add_flag("--json", job->json, "Print {removed: [names]}");
  CLI::App* list = subcommand(sequence, "list", "List the sequences and their steps", *job, &ScenarioJob::sequence_list, context, job);
  list->add_option("NAME", job->name, "Only this sequence");
  list->add_flag("--json", job->json, "Print {sequences: [{name, steps: [{index, type, ...the file's keys}]}]}");

  CLI::App* step = scenario->add_subcommand("step", "Steps of a training sequence: add, remove");
  step->require_subcommand(1);
  CLI::App* step_add = subcommand(step, "add", "Add a step (appended, or inserted before --at INDEX)", *job,
                                  &ScenarioJob::step_add, context, job);
  step_add->add_option("SEQUENCE", job->sequence, "The sequence")->required();
  add_step_options(step_add, job->step);
  step_add->add_option("--at", job->index, "Insert before this step (0: first; default: append)");
  step_add->add_flag("--json", job->json, "Print the step as `sequence list --json` does");
  CLI::App* step_remove = subcommand(step, "remove", "Remove a step", *job, &ScenarioJob::step_remove, context, job);
  step_remove->add_option("SEQUENCE", job->sequence, "The sequence")->required();
  step_remove->add_option("INDEX", job->index, "The step's index (0: first)")->required();
  step_remove->add_flag("--json", job->json, "Print {removed: step}");
}

void setup_scenario(CLI::App& root, AppContext& context) {
  auto job = std::make_shared<ScenarioJob>();
  CLI::App* scenario = root.add_subcommand("scenario", "Edit scenario files from scripts: new, list, add, set, remove, validate, sequence, step");
  scenario->require_subcommand(1);
  CLI::App* create = subcommand(scenario, "new", "Create a scenario: the trainer, a camera and a floor", *job,
                                &ScenarioJob::create, context, job);
  create->add_option("--name", job->scenario_name, "The scenario's name (default: the file's stem)");
  create->add_option("--character", job->character, "Character model, stored relative to the file")->capture_default_str();
  create->add_flag("--force", job->force, "Replace an existing file");
  create->add_flag("--json", job->json, "Print {created, character}");
  CLI::App* list = subcommand(scenario, "list", "List objects and sequences", *job, &ScenarioJob::list, context, job);
  list->add_flag("--json", job->json, "Print {objects: [{name, shape|model, position, yaw_deg, selectable, anchor}], sequences: [names]}");
  CLI::App* add = subcommand(scenario, "add", "Add an object: a primitive (--shape) or a glTF prop (--model)", *job,
                             &ScenarioJob::add, context, job);
  add->add_option("--name", job->name, "The new object's name (unique)")->required();
  add_edit_options(add, job->edits);
  add->add_flag("--json", job->json, "Print the object as `list --json` does");
  CLI::App* set = subcommand(scenario, "set", "Change an object", *job, &ScenarioJob::set, context, job);
  set->add_option("NAME", job->name, "The object to change")->required();
  set->add_option("--rename", job->edits.rename, "New name (sequence steps follow it)");
  add_edit_options(set, job->edits);
  set->add_flag("--json", job->json, "Print the object as `list --json` does");
  CLI::App* remove = subcommand(scenario, "remove", "Remove objects", *job, &ScenarioJob::remove, context, job);
  remove->add_option("NAME", job->names, "Objects to remove")->required();
  remove->add_flag("--json", job->json, "Print {removed: [names]}");
  CLI::App* validate = subcommand(scenario, "validate", "Check a scenario as the loader does, and that its files load",
                                  *job, &ScenarioJob::validate, context, job);
  validate->add_flag("--json", job->json, "Print {file, ok, error, objects, sequences}");
  setup_sequence_commands(scenario, context, job);
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(scenario, dx::app::setup_scenario);
