#pragma once
// Pointing as systems of the runtime (`deixis run`):
//   input    gesture_request   a changed Selection becomes a GestureRequest entity
//   animate  gesture_playback  requests are solved (blend.inverse through the plugin host);
//                              the playing gesture sets the character's pose
//   present  pointing_debug    cone, finger ray, target and trajectory into the Scene's debug draw
// plus the "Pointing" panel.
#include <memory>
#include <string>

#include "deixis/app/pointing_session.hpp"
#include "deixis/runtime/app.hpp"

namespace dx::runtime {
struct Character;
struct CharacterPose;
}  // namespace dx::runtime

namespace dx::app {

// The character that points (the world's first, with its pose in *pose), or null.
runtime::Character* pointing_character(ecs::World& world, runtime::CharacterPose** pose);

class PointingFeature {
 public:
  // Adds the systems and the panel to `app`; both must outlive the app's frames.
  PointingFeature(runtime::App& app, PointingOptions options);

  bool available() const { return session_->available(); }
  const std::string& load_error() const { return session_->load_error(); }
  const PointingSession& session() const { return *session_; }
  PointingSession& session() { return *session_; }  // the sequence player's point steps
  void reload() { session_->reload(); }

 private:
  std::unique_ptr<PointingSession> session_;
};

}  // namespace dx::app
