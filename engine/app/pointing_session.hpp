#pragma once
// Pointing in `deixis run`: selecting an object makes the trainer perform the gesture
// synthesized by inverse blending towards the object's anchor, through the operation
// "blend.inverse" of the plugin host (engine/ops; "motion.mirror" for the other arm).
// The session loads the gesture cluster once, and gives the viewer its hooks:
//   on_select / a changed stage selection -> solve, play the motion from its first frame;
//   on_update -> the motion's pose at the elapsed time, the cone, finger ray, target marker
//                and hand trajectory (each toggled in the panel);
//   panels    -> the "Pointing" panel (status, reason, arm, weights, iterations, errors).
// A database that cannot be loaded is not fatal: the viewer runs and the panel says why.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "deixis/ops/blend.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/plugin/plugin_host.hpp"
#include "deixis/render/viewer.hpp"

namespace dx::app {

struct PointingOptions {
  std::string db_path;          // resolved path of the gesture database
  std::string cluster = "point";
  bool hold_stroke = false;     // stay in the stroke posture instead of returning to rest
  // Plugins: <executable_dir>/plugins ("" : the running executable's folder), DEIXIS_PLUGIN_PATH,
  // and these extra folders first (--plugin-path).
  std::string executable_dir;
  std::vector<std::string> plugin_paths;
};

// What the last selection gave; also what `deixis run --report` writes.
struct PointingState {
  std::string status = "none";  // none | unavailable | ok | unreachable | insufficient_examples | error
  std::string reason;
  std::string object;           // selected object's name
  glm::vec3 target_world{0.0f};
  std::optional<ops::BlendOutcome> result;
  const ops::ClusterSource* source = nullptr;
  std::vector<glm::vec3> hand_path_world;  // wrist over the whole motion (trajectory)
  std::optional<double> start_time;        // viewer time of the motion's first frame
  double played_s = 0.0;                   // motion time at the last update
  ops::Ray drawn_ray_world;                // finger ray of the last drawn pose
  bool drawn = false;
};

class PointingSession {
 public:
  // Loads the cluster (the demonstrated arm); on failure the session stays unavailable and
  // load_error() says why.
  explicit PointingSession(PointingOptions options);

  const std::string& load_error() const { return load_error_; }
  bool available() const { return load_error_.empty(); }
  const PointingState& state() const { return state_; }

  render::ViewerHooks hooks();
  nlohmann::ordered_json report_json() const;

  // Hook bodies (public for the hooks' lambdas).
  void select(render::Stage& stage, int object);
  void update(render::Stage& stage, double time_s);
  void draw_panel();

 private:
  Result<const ops::ClusterSource*> source_for(dx::Arm arm);
  void solve(const render::Stage& stage, int object);
  void draw_debug(render::Stage& stage, const std::vector<glm::mat4>& joint_model);

  PointingOptions options_;
  std::string load_error_;
  std::unique_ptr<PluginHost> host_;
  std::vector<std::unique_ptr<ops::ClusterSource>> sources_;  // one per arm, loaded on demand
  PointingState state_;
  int handled_selection_ = -1;
  bool show_cone_ = true;
  bool show_ray_ = true;
  bool show_trajectory_ = true;
  bool show_target_ = true;
};

}  // namespace dx::app
