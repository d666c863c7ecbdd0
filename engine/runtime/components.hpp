#pragma once
// The plain components and resources of the live runtime (`deixis run`). Every character,
// scenario object, camera, open device and gesture request is an entity; systems
// (systems.hpp) read and write these structs in the phases input -> animate -> constrain
// -> present. Nothing here owns a GPU object or a plugin: those stay in the App.
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include <deixis/plugin.h>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/math.hpp"
#include "deixis/ecs/entity.hpp"
#include "deixis/vest/mapping.hpp"
#include "deixis/render/scene.hpp"

namespace dx::runtime {

struct Name {
  std::string value;
};

// ---- characters ---------------------------------------------------------------------------

// A skinned model placed in the world. `skeleton` points into the renderer's model info,
// which outlives the world.
struct Character {
  render::ModelId model = -1;
  glm::mat4 transform{1.0f};  // model space -> world
  const Skeleton* skeleton = nullptr;
  const Motion* animation = nullptr;  // the model's default animation, or nullptr
};

// The pose the Animate phase writes (local rotations) and the Constrain phase completes
// (model matrices by forward kinematics). `source` names who set it this step.
struct CharacterPose {
  glm::vec3 root_translation{0.0f};
  std::vector<glm::quat> local_rotations;
  std::vector<glm::mat4> joint_model;  // FK output, model space
  const char* source = "rest";         // rest | animation | device | gesture
};

// Plays the character's default animation in a loop while no other pose source drives it.
struct AnimationPlayback {
  bool playing = true;
  double time_s = 0.0;
};

// A character driven by the vest: each site bound to a device channel and a joint, the
// T-pose calibration, and its state (docs/vest.md).
struct DeviceDrive {
  struct Binding {
    ecs::Entity device;    // the DeviceInput entity
    uint32_t channel = 0;  // its orientation channel
    int joint = -1;        // skeleton joint
    size_t site = 0;       // index into `sites`
  };
  enum class State { Uncalibrated, Countdown, Calibrated, Failed };
  ecs::Entity device;                 // the device of the first binding (for single-device callers)
  std::vector<Binding> bindings;      // parents first
  std::vector<vest::SiteBinding> sites;  // one per binding, same order
  std::string channel_names_key;      // the channel lists the bindings were made for
  State state = State::Uncalibrated;
  double countdown_end_s = 0;         // scenario time the countdown ends at
  std::vector<vest::SiteReading> countdown_readings;  // at the countdown's start: did the performer hold still?
  std::vector<std::vector<vest::SiteReading>> held_readings;  // each step of the countdown's last calibration_window_s
  vest::Calibration calibration;      // valid in Calibrated
  std::string message;                // why it failed, or what the last calibration did
  std::vector<std::string> missing;   // the vest's sites no device feeds (no channel of that name)
  std::vector<glm::quat> rest_model;  // cached for the mapping job
  std::vector<float> shares;
  // The glove: value i of its analog channel bends finger joint fingers[i].joint (-1: no role).
  struct Finger {
    int joint = -1;
    glm::vec3 axis{1, 0, 0};  // the bend axis in the joint's frame
    float max_deg = 0;        // the bend at flexion 1
  };
  ecs::Entity glove_device;
  uint32_t glove_channel = 0;
  std::vector<Finger> fingers;
};
const char* to_string(DeviceDrive::State state);

// ---- scenario -----------------------------------------------------------------------------

// A scenario object (its draw data; `index` is its place in the scenario and the Scene).
struct SceneObject {
  int index = 0;
  render::ObjectDraw draw;
};

struct CameraView {
  render::Camera camera;
  bool active = true;
};

// ---- devices ------------------------------------------------------------------------------

// Latest reading of one channel of a device.
struct ChannelReading {
  dx_channel_info info{};
  bool valid = false;                 // a sample arrived since the channel appeared
  uint64_t timestamp_ns = 0;          // host clock
  uint64_t device_time_ns = 0;        // 0: the device has no clock
  uint64_t sequence = 0;
  uint32_t flags = 0;
  glm::quat orientation{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 vector{0.0f};             // accelerometer / gyroscope / magnetometer
  std::vector<float> analog;
};

struct ButtonEvent {
  uint32_t channel = 0;
  uint32_t code = 0;
  bool pressed = false;
  uint64_t timestamp_ns = 0;
};

// One open device (a DeviceManager slot) as the rest of the world sees it.
struct DeviceInput {
  int device_id = -1;                 // DeviceManager slot
  std::string name;                   // e.g. "sim_device#1"
  std::vector<ChannelReading> channels;
  std::deque<ButtonEvent> buttons;    // newest last; consumers pop what they handle (at most 256 kept)
  uint64_t samples_consumed = 0;
  uint64_t last_sample_ns = 0;        // host timestamp of the newest sample consumed
};

// ---- gestures -----------------------------------------------------------------------------

// A request to point at a scenario object; the pointing feature consumes it.
struct GestureRequest {
  int object = -1;                    // scenario object index; -1: clear
  std::string object_name;
  glm::vec3 target_world{0.0f};
};

// ---- resources ----------------------------------------------------------------------------

// The selected scenario object; `changed` is set when the selection moves and cleared by the
// system that turns it into a GestureRequest.
struct Selection {
  int object = -1;
  bool changed = false;
};

// Per-frame input from the window (or a script): clicks and camera gestures.
struct FrameInput {
  std::vector<glm::vec2> clicks;      // window pixels, left clicks that were not drags
  glm::vec2 orbit{0.0f};              // pixels dragged with the left button
  glm::vec2 pan{0.0f};                // pixels dragged with the right/middle button
  float zoom = 0.0f;                  // wheel steps
  glm::vec2 window_size{1.0f};
  float viewport_height = 1.0f;
};

}  // namespace dx::runtime
