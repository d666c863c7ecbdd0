#include <gtest/gtest.h>

#include "deixis/render/picking.hpp"

namespace dx::render {
namespace {

ObjectDraw box_at(const std::string& name, glm::vec3 position, float size = 1.0f) {
  ObjectDraw o;
  o.name = name;
  o.transform = glm::scale(glm::translate(glm::mat4(1.0f), position), glm::vec3(size));
  return o;
}

TEST(Picking, CentreRayHitsTheTargetedObject) {
  Scene scene;
  scene.camera.position = {0, 1, 5};
  scene.camera.target = {0, 1, 0};
  scene.objects.push_back(box_at("left", {-2, 1, 0}, 0.5f));
  scene.objects.push_back(box_at("middle", {0, 1, 0}, 0.5f));
  const Ray ray = camera_ray(scene.camera, 640, 480, 320, 240);
  EXPECT_NEAR(ray.direction.z, -1.0f, 1e-4f);
  EXPECT_EQ(pick_object(scene, ray), 1);
}

TEST(Picking, OffCentrePixelHitsTheObjectSeenThere) {
  Scene scene;
  scene.camera.position = {0, 1, 5};
  scene.camera.target = {0, 1, 0};
  scene.objects.push_back(box_at("right", {1.5f, 1, 0}, 0.5f));
  // Project the object's centre to a pixel and pick there.
  const glm::vec4 clip = scene.camera.projection(640.0f / 480.0f) * scene.camera.view() * glm::vec4(1.5f, 1, 0, 1);
  const float x = (clip.x / clip.w * 0.5f + 0.5f) * 640.0f, y = (clip.y / clip.w * 0.5f + 0.5f) * 480.0f;
  EXPECT_GT(x, 320.0f);
  EXPECT_EQ(pick_object(scene, camera_ray(scene.camera, 640, 480, x, y)), 0);
  EXPECT_EQ(pick_object(scene, camera_ray(scene.camera, 640, 480, 640 - x, y)), -1);
}

TEST(Picking, NearestOfTwoOverlappingObjectsWins) {
  Scene scene;
  scene.objects.push_back(box_at("far", {0, 0, -3}));
  scene.objects.push_back(box_at("near", {0, 0, -1}, 0.5f));
  const Ray ray{{0, 0, 2}, {0, 0, -1}};
  EXPECT_EQ(pick_object(scene, ray), 1);
  auto t = intersect_box(ray, scene.objects[1].transform, scene.objects[1].local_min, scene.objects[1].local_max);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 2.75f, 1e-4f);  // world units despite the 0.5 scale
  scene.objects[1].visible = false;
  EXPECT_EQ(pick_object(scene, ray), 0);
}

TEST(Picking, RotatedBoxUsesItsOrientedBounds) {
  ObjectDraw thin;
  thin.transform = glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 1, 0)) *
                   glm::scale(glm::mat4(1.0f), glm::vec3(4.0f, 0.2f, 0.2f));  // long along Z after rotation
  EXPECT_TRUE(intersect_box({{0, 0, 5}, {0, 0, -1}}, thin.transform, thin.local_min, thin.local_max));
  EXPECT_TRUE(intersect_box({{0.05f, 0, -1.8f + 5}, {0, 0, -1}}, thin.transform, thin.local_min, thin.local_max));
  EXPECT_FALSE(intersect_box({{1.0f, 0, 5}, {0, 0, -1}}, thin.transform, thin.local_min, thin.local_max));
}

TEST(OrbitCamera, RoundTripsACamera) {
  Camera camera;
  camera.position = {1, 2, 3};
  camera.target = {0, 1, 0};
  OrbitCamera orbit = OrbitCamera::from(camera);
  Camera back;
  orbit.apply(back);
  EXPECT_NEAR(glm::distance(back.position, camera.position), 0.0f, 1e-4f);
  orbit.zoom(3);
  orbit.apply(back);
  EXPECT_LT(glm::distance(back.position, back.target), glm::distance(camera.position, camera.target));
}

}  // namespace
}  // namespace dx::render
