#include "deixis/app/pointing_systems.hpp"

#include "deixis/runtime/components.hpp"

namespace dx::app {
namespace {

using runtime::Character;
using runtime::CharacterPose;
using runtime::GestureRequest;

void request_gestures(ecs::World& world, const ecs::Tick&) {
  runtime::Selection* selection = world.resource<runtime::Selection>();
  const render::Scene* scene = world.resource<render::Scene>();
  if (!selection || !scene || !selection->changed) return;
  selection->changed = false;
  GestureRequest request;
  request.object = selection->object;
  if (request.object >= 0 && size_t(request.object) < scene->objects.size()) {
    request.object_name = scene->objects[size_t(request.object)].name;
    request.target_world = scene->objects[size_t(request.object)].anchor;
  }
  const ecs::Entity e = world.create();
  world.add(e, runtime::Name{"gesture request " + request.object_name});
  world.add(e, request);
}

void play_gestures(ecs::World& world, const ecs::Tick& tick, PointingSession& session) {
  CharacterPose* pose = nullptr;
  Character* character = pointing_character(world, &pose);
  const render::Scene* scene = world.resource<render::Scene>();
  std::vector<ecs::Entity> handled;
  world.each<GestureRequest>([&](ecs::Entity e, GestureRequest& request) {
    if (character && scene) {
      const PointingCharacter who{character->transform, character->skeleton ? character->skeleton->size() : 0};
      session.select(scene->objects, request.object, who, tick.time);
    }
    handled.push_back(e);
  });
  for (const ecs::Entity e : handled) world.destroy(e);
  if (!pose) return;
  if (std::optional<Pose> gesture = session.pose(tick.time)) {
    pose->local_rotations = std::move(gesture->local_rotations);
    pose->root_translation = gesture->root_translation;
    pose->source = "gesture";
  }
}

}  // namespace

Character* pointing_character(ecs::World& world, CharacterPose** pose) {
  Character* found = nullptr;
  world.each<Character, CharacterPose>([&](Character& c, CharacterPose& p) {
    if (found) return;
    found = &c;
    *pose = &p;
  });
  return found;
}

PointingFeature::PointingFeature(runtime::App& app, PointingOptions options)
    : session_(std::make_unique<PointingSession>(app.host(), std::move(options))) {
  PointingSession& session = *session_;
  ecs::World& world = app.world();
  world.add_system(ecs::Phase::Input, "gesture_request", request_gestures);
  world.add_system(ecs::Phase::Animate, "gesture_playback",
                   [&session](ecs::World& w, const ecs::Tick& t) { play_gestures(w, t, session); });
  world.add_system(ecs::Phase::Present, "pointing_debug", [&session](ecs::World& w, const ecs::Tick&) {
    render::Scene* scene = w.resource<render::Scene>();
    if (scene && !scene->characters.empty()) session.draw_debug(scene->debug, scene->characters.front().transform);
  });
  app.add_panel([&session] { session.draw_panel(); });
}

}  // namespace dx::app
