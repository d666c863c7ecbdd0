#version 450
// Linear blend skinning, once per frame for each skinned mesh instance: the shadow and main
// passes then draw the skinned positions as plain vertices (on CPU rasterisers the vertex
// stage runs single-threaded, and it ran the skinning twice).
layout(local_size_x = 64) in;

struct PositionNormal {
  vec4 position;
  vec4 normal;
};

layout(std430, set = 0, binding = 0) readonly buffer Joints { mat4 joints[]; };  // joint_model * inverse_bind
layout(std430, set = 0, binding = 1) writeonly buffer Skinned { PositionNormal skinned[]; };
layout(std430, set = 0, binding = 2) readonly buffer Rest { PositionNormal rest[]; };
// Per vertex: (uv.x, uv.y, joints 0|1, joints 2|3) as bits, then the four weights.
layout(std430, set = 0, binding = 3) readonly buffer Attributes { uvec4 attributes[]; };

layout(push_constant) uniform Job {
  uint first_vertex;  // in Rest/Attributes
  uint vertex_count;
  uint first_joint;   // in Joints
  uint first_output;  // in Skinned
} job;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= job.vertex_count) return;
  uint v = job.first_vertex + i;
  uvec4 packed_joints = attributes[2 * v];
  vec4 weights = uintBitsToFloat(attributes[2 * v + 1]);
  uvec4 j = uvec4(packed_joints.z & 0xFFFFu, packed_joints.z >> 16, packed_joints.w & 0xFFFFu, packed_joints.w >> 16);
  uint base = job.first_joint;
  mat4 skin = weights.x * joints[base + j.x] + weights.y * joints[base + j.y] + weights.z * joints[base + j.z] +
              weights.w * joints[base + j.w];
  skinned[job.first_output + i].position = vec4((skin * vec4(rest[v].position.xyz, 1.0)).xyz, 1.0);
  skinned[job.first_output + i].normal = vec4(mat3(skin) * rest[v].normal.xyz, 0.0);
}
