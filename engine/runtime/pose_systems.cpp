// Animate and constrain phases for characters: default animation, forward kinematics.
#include <cmath>

#include "deixis/anim/fk.hpp"
#include "deixis/runtime/systems.hpp"

namespace dx::runtime {

// Starts every step from the rest pose or the default animation; later Animate systems
// (device_drive, gestures) overwrite the joints they drive.
void animation_playback(ecs::World& world, const ecs::Tick& tick) {
  world.each<Character, CharacterPose>([&](ecs::Entity e, Character& c, CharacterPose& pose) {
    if (!c.skeleton) return;
    AnimationPlayback* playback = world.get<AnimationPlayback>(e);
    if (playback && playback->playing) playback->time_s += tick.dt;
    if (c.animation && playback) {
      const double duration = c.animation->duration();
      Pose sampled = sample(*c.animation, duration > 0.0 ? std::fmod(playback->time_s, duration) : 0.0);
      pose.local_rotations = std::move(sampled.local_rotations);
      pose.root_translation = sampled.root_translation;
      pose.source = "animation";
      return;
    }
    const Pose rest = Pose::rest(*c.skeleton);
    pose.local_rotations = rest.local_rotations;
    pose.root_translation = rest.root_translation;
    pose.source = "rest";
  });
}

void forward_kinematics(ecs::World& world, const ecs::Tick&) {
  world.each<Character, CharacterPose>([](Character& c, CharacterPose& pose) {
    if (!c.skeleton || pose.local_rotations.size() != c.skeleton->size()) return;
    Pose p;
    p.root_translation = pose.root_translation;
    p.local_rotations = pose.local_rotations;
    pose.joint_model = model_matrices(*c.skeleton, p);
  });
}

}  // namespace dx::runtime
