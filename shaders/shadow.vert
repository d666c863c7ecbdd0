#version 450
#extension GL_GOOGLE_include_directive : require
// Depth-only shadow pass: positions in the light's view, nothing else (the pass is vertex-bound
// on CPU rasterisers, so it carries no outputs).
#include "common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 3) in uvec4 in_joints;
layout(location = 4) in vec4 in_weights;

layout(std430, set = 0, binding = 1) readonly buffer Joints { mat4 joints[]; };

void main() {
  mat4 world = draw.model;
  if ((draw.info.y & 1) != 0) {
    int base = draw.info.x;
    world = world * (in_weights.x * joints[base + int(in_joints.x)] + in_weights.y * joints[base + int(in_joints.y)] +
                     in_weights.z * joints[base + int(in_joints.z)] + in_weights.w * joints[base + int(in_joints.w)]);
  }
  gl_Position = frame.light_view_proj * (world * vec4(in_position, 1.0));
}
