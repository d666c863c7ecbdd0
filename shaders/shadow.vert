#version 450
#extension GL_GOOGLE_include_directive : require
// Depth-only shadow pass: positions in the light's view, nothing else (the pass is vertex-bound
// on CPU rasterisers, so it carries no outputs). Skinned meshes arrive skinned (skin.comp).
#include "common.glsl"

layout(location = 0) in vec3 in_position;

void main() {
  gl_Position = frame.light_view_proj * (draw.model * vec4(in_position, 1.0));
}
