#pragma once
// Training sequences played in `deixis run` (docs/scenarios.md, "Sequences"): the Sequence
// panel lists the scenario's sequences with Play / Stop and the current step, and the trainer
// performs the steps as `deixis render sequence` renders them:
//   point           through the pointing session (blend.inverse), the stroke held hold_s;
//   caption         drawn at the bottom of the view (render::draw_caption, an App overlay:
//                   offscreen frames show it too) from then on;
//   hold            the trainer stands for `seconds`;
//   wait_click      waits for a click in the view, Space or Enter, or the panel's Continue
//                   button; offscreen (nobody clicks) it pauses offscreen_s;
//   look_at_camera  the head turns to the view's camera through the operation gaze.look;
//   camera          the view cuts to that scenario camera.
// Its systems: input "sequence_input" (while a sequence plays the view's clicks do not start
// gestures of their own) and animate "sequence_playback", after gesture_playback so the
// step's pose wins. A step that cannot be performed stops the sequence; the panel and the
// report say which step and why.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "deixis/anim/motion.hpp"
#include "deixis/app/pointing_session.hpp"
#include "deixis/asset/scenario.hpp"
#include "deixis/runtime/app.hpp"

namespace dx::app {

class SequencePlayer {
 public:
  // Adds the systems and the panel to `app` (both must outlive its frames). `pointing` may be
  // null (--no-pointing): point steps then stop the sequence, saying so.
  SequencePlayer(runtime::App& app, PointingSession* pointing, Scenario scenario);

  // `deixis run --edit`: the panel lists and plays the edited scenario `live` (a copy of the
  // sequence is taken at Play, so edits never change a running one) and, while none plays,
  // draws `editing` under its buttons (EditorFeature::draw_sequence_editor; its argument is
  // the panel's chosen sequence). `live` must outlive the player.
  void edit_with(const Scenario& live, std::function<void(size_t& chosen)> editing);

  // Starts `name` at the next step of the world (fails naming the scenario's sequences).
  Status play(const std::string& name);
  void stop();
  bool playing() const { return current_.has_value(); }

  // {"sequence", "state": playing|finished|stopped|failed|idle, "error", "steps": [{index,
  //  type, start_s, end_s (null when it did not end), "status" (point steps)}]}: `deixis run
  //  --report`. Times are the world's (scenario) seconds.
  nlohmann::ordered_json report_json() const;

 private:
  struct StepLog {
    size_t index = 0;
    double start_s = 0.0;
    std::optional<double> end_s;
    std::string status;  // point: the pointing status
  };

  void input(ecs::World& world);
  void animate(ecs::World& world, double time_s);
  // Enters steps until one takes time (or the sequence ends); false when a step failed.
  bool enter_steps(ecs::World& world, double time_s);
  Status enter(ecs::World& world, const SequenceStep& step, double time_s);
  Status enter_point(ecs::World& world, const SequenceStep& step, double time_s);
  Status enter_look(ecs::World& world, const SequenceStep& step);
  Status cut_to(ecs::World& world, const std::string& camera);
  // Poses the trainer for the running step; true when the step is over.
  bool perform(ecs::World& world, const SequenceStep& step, double local_s);
  void finish(const char* state, std::string error = "");
  std::string step_label(size_t index) const;
  void draw_panel();
  const Scenario& scenario() const { return live_ ? *live_ : scenario_; }

  runtime::App& app_;
  PointingSession* pointing_;
  Scenario scenario_;
  const Scenario* live_ = nullptr;      // edit_with: the edited scenario, else scenario_
  std::function<void(size_t&)> editing_;
  ScenarioSequence playing_;            // the sequence Play started (a copy)
  const ScenarioSequence* sequence_ = nullptr;  // &playing_ once one was played
  size_t chosen_ = 0;                   // the panel's selected sequence
  std::optional<size_t> current_;       // the running step
  bool started_ = false;                // the first step was entered
  double step_start_s_ = 0.0;
  double step_length_s_ = 0.0;          // point: the gesture plus hold_s; hold, look: seconds
  double stroke_s_ = 0.0;               // point: the stroke, after the gesture's start
  Motion look_;                         // look_at_camera: gaze.look's motion
  std::string caption_;
  bool continue_requested_ = false;     // a click, a key or Continue (wait_click)
  std::string state_ = "idle";
  std::string error_;
  std::vector<StepLog> log_;
};

}  // namespace dx::app
