#include "deixis/asset/scenario.hpp"

#include "deixis/asset/content_root.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace dx {
namespace {

using nlohmann::json;
using ordered = nlohmann::ordered_json;

// ---- Reading -----------------------------------------------------------------------------

// Walks the document; the first problem becomes the error, named by file and JSON path.
struct Reader {
  std::string source;
  std::optional<Error> error;

  bool fail(const std::string& path, const std::string& reason) {
    if (!error) error = make_error("{}: {}: {}", source, path.empty() ? "/" : path, reason);
    return false;
  }
  // An object whose keys all come from `allowed` and that has every key in `required`.
  bool object(const json& j, const std::string& path, std::initializer_list<const char*> allowed,
              std::initializer_list<const char*> required = {}) {
    if (!j.is_object()) return fail(path, "expected an object");
    for (const auto& [key, value] : j.items()) {
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (!known) return fail(path + "/" + key, "unknown key");
    }
    for (const char* r : required)
      if (!j.contains(r)) return fail(path + "/" + r, "missing");
    return true;
  }
  bool number(const json& j, const std::string& path, float& out, float lo = -1e6f, float hi = 1e6f) {
    if (!j.is_number()) return fail(path, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v) || v < lo || v > hi) return fail(path, fmt::format("expected a number in [{}, {}]", lo, hi));
    out = static_cast<float>(v);
    return true;
  }
  bool numbers(const json& j, const std::string& path, float* out, int n, float lo = -1e6f, float hi = 1e6f) {
    if (!j.is_array() || static_cast<int>(j.size()) != n) return fail(path, fmt::format("expected {} numbers", n));
    for (int i = 0; i < n; ++i) {
      if (!j[i].is_number()) return fail(path, fmt::format("expected {} numbers", n));
      if (!number(j[i], path + "/" + std::to_string(i), out[i], lo, hi)) return false;
    }
    return true;
  }
  bool vec3(const json& j, const std::string& path, glm::vec3& out, float lo = -1e6f, float hi = 1e6f) {
    return numbers(j, path, &out.x, 3, lo, hi);
  }
  bool color(const json& j, const std::string& path, glm::vec4& out) {
    if (j.is_array() && j.size() == 3) {
      out.w = 1.0f;
      return numbers(j, path, &out.x, 3, 0.0f, 1.0f);
    }
    if (!j.is_array() || j.size() != 4) return fail(path, "expected 3 or 4 numbers (RGB or RGBA in 0..1)");
    return numbers(j, path, &out.x, 4, 0.0f, 1.0f);
  }
  bool rgb(const json& j, const std::string& path, glm::vec3& out) { return vec3(j, path, out, 0.0f, 1.0f); }
  bool string(const json& j, const std::string& path, std::string& out, bool allow_empty = true) {
    if (!j.is_string()) return fail(path, "expected a string");
    out = j.get<std::string>();
    if (!allow_empty && out.empty()) return fail(path, "must not be empty");
    return true;
  }
  bool boolean(const json& j, const std::string& path, bool& out) {
    if (!j.is_boolean()) return fail(path, "expected true or false");
    out = j.get<bool>();
    return true;
  }

  bool transform(const json& j, const std::string& path, ScenarioTransform& t) {
    if (!object(j, path, {"position", "rotation", "scale"})) return false;
    if (j.contains("position") && !vec3(j["position"], path + "/position", t.position)) return false;
    if (j.contains("rotation") && !vec3(j["rotation"], path + "/rotation", t.rotation_deg, -3600.0f, 3600.0f)) return false;
    if (j.contains("scale")) {
      if (!vec3(j["scale"], path + "/scale", t.scale)) return false;
      for (int i = 0; i < 3; ++i)
        if (t.scale[i] == 0.0f) return fail(path + "/scale/" + std::to_string(i), "must not be 0");
    }
    return true;
  }

  bool character(const json& j, const std::string& path, ScenarioCharacter& c) {
    if (!object(j, path, {"model", "humanoid_mapping", "transform", "ik_limits"}, {"model"})) return false;
    if (!string(j["model"], path + "/model", c.model, false)) return false;
    if (j.contains("humanoid_mapping") && !string(j["humanoid_mapping"], path + "/humanoid_mapping", c.humanoid_mapping))
      return false;
    if (j.contains("ik_limits")) {
      auto limits = parse_character_arm_limits(j["ik_limits"], source, path + "/ik_limits");
      if (!limits) {
        if (!error) error = limits.error();
        return false;
      }
      c.ik_limits = *limits;
    }
    return !j.contains("transform") || transform(j["transform"], path + "/transform", c.transform);
  }

  bool camera(const json& j, const std::string& path, ScenarioCamera& c) {
    if (!object(j, path, {"name", "position", "target", "fov_deg"}, {"name", "position", "target"})) return false;
    if (!string(j["name"], path + "/name", c.name, false)) return false;
    if (!vec3(j["position"], path + "/position", c.position) || !vec3(j["target"], path + "/target", c.target)) return false;
    if (j.contains("fov_deg") && !number(j["fov_deg"], path + "/fov_deg", c.fov_deg, 1.0f, 179.0f)) return false;
    if (glm::length(c.target - c.position) < 1e-4f) return fail(path + "/target", "equals the position");
    return true;
  }

  bool lights(const json& j, const std::string& path, ScenarioLights& l) {
    if (!object(j, path, {"key", "ambient"})) return false;
    if (j.contains("key")) {
      const json& k = j["key"];
      const std::string p = path + "/key";
      if (!object(k, p, {"direction", "color", "intensity"})) return false;
      if (k.contains("direction")) {
        if (!vec3(k["direction"], p + "/direction", l.key_direction)) return false;
        const float length = glm::length(l.key_direction);
        if (length < 1e-6f) return fail(p + "/direction", "must not be zero");
        // Already unit vectors (as saved) stay bit-exact, so load(save(s)) == s.
        if (std::fabs(length - 1.0f) > 1e-5f) l.key_direction /= length;
      }
      if (k.contains("color") && !rgb(k["color"], p + "/color", l.key_color)) return false;
      if (k.contains("intensity") && !number(k["intensity"], p + "/intensity", l.key_intensity, 0.0f, 1e5f)) return false;
    }
    if (j.contains("ambient")) {
      const json& a = j["ambient"];
      const std::string p = path + "/ambient";
      if (!object(a, p, {"sky_color", "ground_color", "intensity"})) return false;
      if (a.contains("sky_color") && !rgb(a["sky_color"], p + "/sky_color", l.sky_color)) return false;
      if (a.contains("ground_color") && !rgb(a["ground_color"], p + "/ground_color", l.ground_color)) return false;
      if (a.contains("intensity") && !number(a["intensity"], p + "/intensity", l.ambient_intensity, 0.0f, 1e5f)) return false;
    }
    return true;
  }

  bool shape(const json& j, const std::string& path, ScenarioShape& s) {
    std::string name;
    if (!string(j, path, name)) return false;
    for (ScenarioShape candidate : {ScenarioShape::kBox, ScenarioShape::kSphere, ScenarioShape::kCylinder,
                                    ScenarioShape::kCone, ScenarioShape::kMesh}) {
      if (name == scenario_shape_name(candidate)) {
        s = candidate;
        return true;
      }
    }
    return fail(path, "expected \"box\", \"sphere\", \"cylinder\", \"cone\" or \"mesh\", got \"" + name + "\"");
  }

  bool object_entry(const json& j, const std::string& path, ScenarioObject& o) {
    if (!object(j, path, {"name", "shape", "size", "mesh", "transform", "color", "anchor", "selectable"},
                {"name", "shape"}))
      return false;
    if (!string(j["name"], path + "/name", o.name, false) || !shape(j["shape"], path + "/shape", o.shape)) return false;
    if (o.shape == ScenarioShape::kMesh) {
      if (!j.contains("mesh")) return fail(path + "/mesh", "missing (shape \"mesh\" needs a glTF path)");
      if (j.contains("size")) return fail(path + "/size", "not used by shape \"mesh\" (use transform/scale)");
      if (!string(j["mesh"], path + "/mesh", o.mesh, false)) return false;
    } else {
      if (j.contains("mesh")) return fail(path + "/mesh", "only for shape \"mesh\"");
      if (!j.contains("size")) return fail(path + "/size", "missing");
      if (!vec3(j["size"], path + "/size", o.size, 1e-4f, 1e4f)) return false;
    }
    if (j.contains("transform") && !transform(j["transform"], path + "/transform", o.transform)) return false;
    if (j.contains("color") && !color(j["color"], path + "/color", o.color)) return false;
    if (j.contains("anchor")) {
      glm::vec3 a;
      if (!vec3(j["anchor"], path + "/anchor", a)) return false;
      o.anchor = a;
    }
    return !j.contains("selectable") || boolean(j["selectable"], path + "/selectable", o.selectable);
  }

  bool step_type(const json& j, const std::string& path, SequenceStepType& t) {
    std::string name;
    if (!string(j, path, name)) return false;
    for (SequenceStepType candidate : {SequenceStepType::kPoint, SequenceStepType::kCaption, SequenceStepType::kHold,
                                       SequenceStepType::kWaitClick, SequenceStepType::kLookAtCamera,
                                       SequenceStepType::kCamera}) {
      if (name == sequence_step_type_name(candidate)) {
        t = candidate;
        return true;
      }
    }
    return fail(path, "expected \"point\", \"caption\", \"hold\", \"wait_click\", \"look_at_camera\" or \"camera\", got \"" +
                          name + "\"");
  }

  // Each type has its own keys; a key of another type is an unknown key.
  bool step(const json& j, const std::string& path, SequenceStep& st) {
    if (!j.is_object()) return fail(path, "expected an object");
    if (!j.contains("type")) return fail(path + "/type", "missing");
    if (!step_type(j["type"], path + "/type", st.type)) return false;
    constexpr float kLongest = 600.0f;  // ten minutes: longer is a typo
    switch (st.type) {
      case SequenceStepType::kPoint:
        return object(j, path, {"type", "object", "hold_s"}, {"object"}) &&
               string(j["object"], path + "/object", st.object, false) &&
               (!j.contains("hold_s") || number(j["hold_s"], path + "/hold_s", st.seconds, 0.0f, kLongest));
      case SequenceStepType::kCaption:
        return object(j, path, {"type", "text"}, {"text"}) && string(j["text"], path + "/text", st.text);
      case SequenceStepType::kHold:
      case SequenceStepType::kLookAtCamera:
        if (!object(j, path, {"type", "seconds"}, {"seconds"}) ||
            !number(j["seconds"], path + "/seconds", st.seconds, 0.0f, kLongest))
          return false;
        return st.seconds > 0.0f || fail(path + "/seconds", "must be more than 0");
      case SequenceStepType::kWaitClick:
        st.seconds = 1.0f;
        return object(j, path, {"type", "offscreen_s"}) &&
               (!j.contains("offscreen_s") || number(j["offscreen_s"], path + "/offscreen_s", st.seconds, 0.0f, kLongest));
      case SequenceStepType::kCamera:
        return object(j, path, {"type", "camera"}, {"camera"}) && string(j["camera"], path + "/camera", st.camera, false);
    }
    return fail(path, "unknown step type");
  }

  bool sequence(const json& j, const std::string& path, ScenarioSequence& q) {
    if (!object(j, path, {"name", "steps"}, {"name", "steps"})) return false;
    if (!string(j["name"], path + "/name", q.name, false)) return false;
    if (!j["steps"].is_array() || j["steps"].empty()) return fail(path + "/steps", "expected a non-empty list");
    for (size_t i = 0; i < j["steps"].size(); ++i) {
      SequenceStep st;
      if (!step(j["steps"][i], path + "/steps/" + std::to_string(i), st)) return false;
      q.steps.push_back(std::move(st));
    }
    return true;
  }

  bool scenario(const json& j, Scenario& s) {
    if (!object(j, "", {"name", "description", "character", "cameras", "lights", "objects", "sequences"},
                {"character", "cameras", "objects"}))
      return false;
    if (j.contains("name") && !string(j["name"], "/name", s.name)) return false;
    if (j.contains("description") && !string(j["description"], "/description", s.description)) return false;
    if (!character(j["character"], "/character", s.character)) return false;
    if (!j["cameras"].is_array() || j["cameras"].empty()) return fail("/cameras", "expected a non-empty list");
    for (size_t i = 0; i < j["cameras"].size(); ++i) {
      ScenarioCamera c;
      if (!camera(j["cameras"][i], "/cameras/" + std::to_string(i), c)) return false;
      s.cameras.push_back(std::move(c));
    }
    if (j.contains("lights") && !lights(j["lights"], "/lights", s.lights)) return false;
    if (!j["objects"].is_array()) return fail("/objects", "expected a list");
    for (size_t i = 0; i < j["objects"].size(); ++i) {
      ScenarioObject o;
      if (!object_entry(j["objects"][i], "/objects/" + std::to_string(i), o)) return false;
      s.objects.push_back(std::move(o));
    }
    if (!j.contains("sequences")) return true;
    if (!j["sequences"].is_array()) return fail("/sequences", "expected a list");
    for (size_t i = 0; i < j["sequences"].size(); ++i) {
      ScenarioSequence q;
      if (!sequence(j["sequences"][i], "/sequences/" + std::to_string(i), q)) return false;
      s.sequences.push_back(std::move(q));
    }
    return true;
  }
};

// Names that must be unique, and steps that must name an existing target or camera.
Status check_names(const Scenario& scenario, const std::string& source) {
  std::set<std::string> names;
  for (size_t i = 0; i < scenario.cameras.size(); ++i)
    if (!names.insert(scenario.cameras[i].name).second)
      return make_error("{}: /cameras/{}/name: camera \"{}\" appears twice", source, i, scenario.cameras[i].name);
  names.clear();
  for (size_t i = 0; i < scenario.objects.size(); ++i)
    if (!names.insert(scenario.objects[i].name).second)
      return make_error("{}: /objects/{}/name: object \"{}\" appears twice", source, i, scenario.objects[i].name);
  names.clear();
  for (size_t i = 0; i < scenario.sequences.size(); ++i)
    if (!names.insert(scenario.sequences[i].name).second)
      return make_error("{}: /sequences/{}/name: sequence \"{}\" appears twice", source, i, scenario.sequences[i].name);
  return {};
}

Status check_step_references(const Scenario& scenario, const std::string& source) {
  for (size_t i = 0; i < scenario.sequences.size(); ++i) {
    const auto& steps = scenario.sequences[i].steps;
    for (size_t k = 0; k < steps.size(); ++k) {
      const std::string path = fmt::format("{}: /sequences/{}/steps/{}", source, i, k);
      if (steps[k].type == SequenceStepType::kPoint) {
        const ScenarioObject* o = scenario.object(steps[k].object);
        if (!o) return make_error("{}/object: no object \"{}\"", path, steps[k].object);
        if (!o->selectable) return make_error("{}/object: \"{}\" is not selectable (scenery)", path, steps[k].object);
      }
      if (steps[k].type == SequenceStepType::kCamera && !scenario.camera(steps[k].camera))
        return make_error("{}/camera: no camera \"{}\"", path, steps[k].camera);
    }
  }
  return {};
}

// ---- Writing -----------------------------------------------------------------------------

// The shortest decimal that reads back as the same float.
double number_out(float v) { return std::stod(fmt::format("{}", v)); }
ordered vec_out(const float* v, int n) {
  ordered a = ordered::array();
  for (int i = 0; i < n; ++i) a.push_back(number_out(v[i]));
  return a;
}
ordered vec_out(const glm::vec3& v) { return vec_out(&v.x, 3); }

// Number lists on one line ("[0.0, 1.5, 2.0]") instead of one number per line.
std::string compact_number_lists(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '[') {
      const size_t close = text.find(']', i);
      const std::string inner = close == std::string::npos ? "" : text.substr(i + 1, close - i - 1);
      const bool numeric = !inner.empty() && inner.find_first_not_of("0123456789.eE+-, \n") == std::string::npos &&
                           inner.find_first_of("0123456789") != std::string::npos;
      if (numeric) {
        out += '[';
        bool space = false;
        for (char c : inner) {
          if (c == ' ' || c == '\n') { space = true; continue; }
          if (space && out.back() == ',') out += ' ';
          space = false;
          out += c;
        }
        out += ']';
        i = close;
        continue;
      }
    }
    out += text[i];
  }
  return out;
}

ordered transform_out(const ScenarioTransform& t) {
  return {{"position", vec_out(t.position)}, {"rotation", vec_out(t.rotation_deg)}, {"scale", vec_out(t.scale)}};
}

ordered step_out(const SequenceStep& st) {
  ordered j;
  j["type"] = sequence_step_type_name(st.type);
  switch (st.type) {
    case SequenceStepType::kPoint:
      j["object"] = st.object;
      j["hold_s"] = number_out(st.seconds);
      break;
    case SequenceStepType::kCaption: j["text"] = st.text; break;
    case SequenceStepType::kHold:
    case SequenceStepType::kLookAtCamera: j["seconds"] = number_out(st.seconds); break;
    case SequenceStepType::kWaitClick: j["offscreen_s"] = number_out(st.seconds); break;
    case SequenceStepType::kCamera: j["camera"] = st.camera; break;
  }
  return j;
}

}  // namespace

const char* scenario_shape_name(ScenarioShape shape) {
  switch (shape) {
    case ScenarioShape::kBox: return "box";
    case ScenarioShape::kSphere: return "sphere";
    case ScenarioShape::kCylinder: return "cylinder";
    case ScenarioShape::kCone: return "cone";
    case ScenarioShape::kMesh: return "mesh";
  }
  return "box";
}

const char* sequence_step_type_name(SequenceStepType type) {
  switch (type) {
    case SequenceStepType::kPoint: return "point";
    case SequenceStepType::kCaption: return "caption";
    case SequenceStepType::kHold: return "hold";
    case SequenceStepType::kWaitClick: return "wait_click";
    case SequenceStepType::kLookAtCamera: return "look_at_camera";
    case SequenceStepType::kCamera: return "camera";
  }
  return "hold";
}

glm::quat ScenarioTransform::rotation() const {
  const glm::vec3 r = glm::radians(rotation_deg);
  return glm::angleAxis(r.z, glm::vec3(0, 0, 1)) * glm::angleAxis(r.y, glm::vec3(0, 1, 0)) *
         glm::angleAxis(r.x, glm::vec3(1, 0, 0));
}

glm::mat4 ScenarioTransform::matrix() const {
  Transform t;
  t.translation = position;
  t.rotation = rotation();
  t.scale = scale;
  return t.matrix();
}

glm::vec3 ScenarioObject::anchor_world() const { return glm::vec3(transform.matrix() * glm::vec4(anchor_local(), 1.0f)); }

const ScenarioCamera* Scenario::camera(const std::string& camera_name) const {
  for (const auto& c : cameras)
    if (c.name == camera_name) return &c;
  return nullptr;
}

const ScenarioObject* Scenario::object(const std::string& object_name) const {
  for (const auto& o : objects)
    if (o.name == object_name) return &o;
  return nullptr;
}

std::string Scenario::resolve(const std::string& path) const {
  const std::filesystem::path p(path);
  if (p.is_absolute() || source_path.empty()) return path;
  return (std::filesystem::path(source_path).parent_path() / p).lexically_normal().string();
}

const ScenarioSequence* Scenario::sequence(const std::string& sequence_name) const {
  for (const auto& q : sequences)
    if (q.name == sequence_name) return &q;
  return nullptr;
}

bool Scenario::operator==(const Scenario& o) const {
  return name == o.name && description == o.description && character == o.character && cameras == o.cameras &&
         lights == o.lights && objects == o.objects && sequences == o.sequences;
}

Status Scenario::validate() const {
  // Same checks as loading (names and references included), by going through the JSON form.
  auto reparsed = parse_scenario(scenario_to_json(*this), source_path.empty() ? "scenario" : source_path);
  if (!reparsed) return reparsed.error();
  return {};
}

Result<Scenario> parse_scenario(const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    return make_error("{}: not valid JSON (byte {}): {}", source, e.byte, e.what());
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    return make_error("{}: not valid JSON: {}", source, e.what());
  }
  Reader reader{source, std::nullopt};
  Scenario scenario;
  scenario.source_path = source;
  if (!reader.scenario(doc, scenario)) return *reader.error;
  if (Status s = check_names(scenario, source); !s) return s.error();
  if (Status s = check_step_references(scenario, source); !s) return s.error();
  return scenario;
}

Result<Scenario> load_scenario(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return make_error("{}: cannot read scenario: {}", path, ec.message());
  if (size > (64u << 20)) return make_error("{}: {} bytes is too large for a scenario (limit 64 MiB)", path, size);
  std::ifstream file(path, std::ios::binary);
  if (!file) return make_error("{}: cannot open scenario", path);
  std::stringstream text;
  text << file.rdbuf();
  auto scenario = parse_scenario(text.str(), path);
  if (!scenario) return scenario;
  if (Status s = check_scenario_paths(*scenario); !s) return s.error();
  return scenario;
}

Status check_scenario_paths(const Scenario& scenario) {
  const ContentFolders folders = ContentFolders::of(scenario.source_path);
  if (Status s = folders.check("/character/model", scenario.character.model); !s) return s;
  if (Status s = folders.check("/character/humanoid_mapping", scenario.character.humanoid_mapping); !s) return s;
  for (size_t i = 0; i < scenario.objects.size(); ++i) {
    if (scenario.objects[i].shape != ScenarioShape::kMesh) continue;
    if (Status s = folders.check(fmt::format("/objects/{}/mesh", i), scenario.objects[i].mesh); !s) return s;
  }
  return {};
}

std::string scenario_to_json(const Scenario& s) {
  ordered doc;
  doc["name"] = s.name;
  doc["description"] = s.description;
  doc["character"] = {{"model", s.character.model}, {"humanoid_mapping", s.character.humanoid_mapping},
                      {"transform", transform_out(s.character.transform)}};
  if (s.character.ik_limits) doc["character"]["ik_limits"] = character_arm_limits_json(*s.character.ik_limits);
  doc["cameras"] = ordered::array();
  for (const auto& c : s.cameras)
    doc["cameras"].push_back({{"name", c.name}, {"position", vec_out(c.position)}, {"target", vec_out(c.target)},
                              {"fov_deg", number_out(c.fov_deg)}});
  doc["lights"] = {{"key", {{"direction", vec_out(s.lights.key_direction)}, {"color", vec_out(s.lights.key_color)},
                            {"intensity", number_out(s.lights.key_intensity)}}},
                   {"ambient", {{"sky_color", vec_out(s.lights.sky_color)},
                                {"ground_color", vec_out(s.lights.ground_color)},
                                {"intensity", number_out(s.lights.ambient_intensity)}}}};
  doc["objects"] = ordered::array();
  for (const auto& o : s.objects) {
    ordered j;
    j["name"] = o.name;
    j["shape"] = scenario_shape_name(o.shape);
    if (o.shape == ScenarioShape::kMesh) j["mesh"] = o.mesh;
    else j["size"] = vec_out(o.size);
    j["transform"] = transform_out(o.transform);
    j["color"] = vec_out(&o.color.x, 4);
    if (o.anchor) j["anchor"] = vec_out(*o.anchor);
    j["selectable"] = o.selectable;
    doc["objects"].push_back(std::move(j));
  }
  doc["sequences"] = ordered::array();
  for (const auto& q : s.sequences) {
    ordered steps = ordered::array();
    for (const auto& st : q.steps) steps.push_back(step_out(st));
    doc["sequences"].push_back({{"name", q.name}, {"steps", std::move(steps)}});
  }
  return compact_number_lists(doc.dump(2)) + "\n";
}

Status save_scenario(const std::string& path, const Scenario& scenario) {
  if (Status s = scenario.validate(); !s) return s;
  // A temporary file in the same folder, renamed over the target: a failed write (full disk,
  // no permission) never leaves a half-written scenario, and rename is atomic on one file system.
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) return make_error("{}: cannot open for writing", path);
    file << scenario_to_json(scenario);
    file.flush();
    if (!file) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      return make_error("{}: write failed", path);
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    return make_error("{}: cannot replace the file: {}", path, ec.message());
  }
  return {};
}

}  // namespace dx
