#version 450
// Skinned and rigid meshes; also the depth-only shadow pass (flag 8).
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in uvec4 in_joints;
layout(location = 4) in vec4 in_weights;

layout(set = 0, binding = 0) uniform Frame {
  mat4 view_proj;
  mat4 light_view_proj;
  vec4 camera_pos;
  vec4 key_dir;
  vec4 key_color;
  vec4 sky;
  vec4 ground;
  vec4 background;
  vec4 params;  // x: shadow texel size, y: ground half size
} frame;
layout(std430, set = 0, binding = 1) readonly buffer Joints { mat4 joints[]; };

layout(push_constant) uniform Draw {
  mat4 model;
  vec4 color;
  ivec4 info;  // x: first joint matrix, y: flags (1 skinned, 2 ground, 4 selected, 8 shadow pass)
} draw;

layout(location = 0) out vec3 out_world;
layout(location = 1) out vec3 out_normal;
layout(location = 2) out vec2 out_uv;

void main() {
  mat4 local = mat4(1.0);
  if ((draw.info.y & 1) != 0) {
    int base = draw.info.x;
    local = in_weights.x * joints[base + int(in_joints.x)] + in_weights.y * joints[base + int(in_joints.y)] +
            in_weights.z * joints[base + int(in_joints.z)] + in_weights.w * joints[base + int(in_joints.w)];
  }
  mat4 world = draw.model * local;
  vec4 position = world * vec4(in_position, 1.0);
  out_world = position.xyz;
  out_normal = mat3(world) * in_normal;
  out_uv = in_uv;
  gl_Position = ((draw.info.y & 8) != 0 ? frame.light_view_proj : frame.view_proj) * position;
}
