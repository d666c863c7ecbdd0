#version 450
#extension GL_GOOGLE_include_directive : require
// Skinned and rigid meshes in the main pass (shadow.vert draws the shadow pass).
#include "common.glsl"

// Stream 0: position and normal (skinned meshes arrive skinned by skin.comp); stream 1: uv.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;

// Three packed outputs: on CPU rasterisers every output costs per vertex and per triangle.
layout(location = 0) out vec4 out_a;       // world position, u   | vertex-lit: colour in light
layout(location = 1) out vec4 out_b;       // normal, v           | vertex-lit: colour in shadow
layout(location = 2) out vec3 out_shadow;  // shadow-map uv and biased depth

void main() {
  vec4 position = draw.model * vec4(in_position, 1.0);
  vec3 normal = mat3(draw.model) * in_normal;
  gl_Position = frame.view_proj * position;

  // The light's projection is orthographic (w = 1) and affine, so interpolating it from the
  // vertices is exact and saves a matrix product per pixel.
  vec3 n = normalize(normal);
  float ndl = max(dot(n, -frame.key_dir.xyz), 0.0);
  vec4 light = frame.light_view_proj * position;
  out_shadow = vec3(light.xy * 0.5 + 0.5, light.z - shadow_bias(ndl));

  // Matte untextured surfaces have no view-dependent term: light them here, in light and in
  // shadow, and let the fragment shader pick by the shadow map. Exact on flat faces (boxes,
  // walls); Gouraud on curved ones.
  if (has(kVertexLit)) {
    vec3 ambient = draw.color.rgb * ambient_light(n);
    out_a = vec4(gamma_encode(tonemap(ambient + draw.color.rgb * frame.key_color.rgb * ndl)), 0.0);
    out_b = vec4(gamma_encode(tonemap(ambient)), 0.0);
  } else {
    out_a = vec4(position.xyz, in_uv.x);
    out_b = vec4(normal, in_uv.y);
  }
}
