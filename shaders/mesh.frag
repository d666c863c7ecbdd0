#version 450
#extension GL_GOOGLE_include_directive : require
// Key light with a shadow map, hemisphere ambient, a highlight on glossy materials; checker
// ground; a rim glow on the selected object. Output is gamma-encoded into a UNORM target.
#include "common.glsl"

layout(location = 0) in vec4 in_a;  // world position, u   | vertex-lit: colour in light
layout(location = 1) in vec4 in_b;  // normal, v           | vertex-lit: colour in shadow
layout(location = 2) in vec3 in_shadow;

layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;
layout(set = 1, binding = 0) uniform sampler2D base_texture;

layout(location = 0) out vec4 out_color;

// 1 lit, 0 in shadow. One tap: the linear-filtered comparison sampler already blends 2x2
// texels (cheap PCF, which matters on CPU rasterisers such as lavapipe).
float shadow_factor() {
  if (any(lessThan(in_shadow.xy, vec2(0.0))) || any(greaterThan(in_shadow.xy, vec2(1.0))) || in_shadow.z > 1.0)
    return 1.0;
  return texture(shadow_map, in_shadow);
}

// x^48 by squaring: pow() is a log/exp pair per lane on CPU rasterisers.
float pow48(float x) {
  float x3 = x * x * x;
  float x6 = x3 * x3;
  float x12 = x6 * x6;
  float x24 = x12 * x12;
  return x24 * x24;
}

void main() {
  if (has(kVertexLit)) {
    out_color = vec4(mix(in_b.rgb, in_a.rgb, shadow_factor()), draw.color.a);
    return;
  }
  vec3 in_world = in_a.xyz;
  vec2 in_uv = vec2(in_a.w, in_b.w);
  vec3 n = normalize(in_b.xyz);
  if (!gl_FrontFacing) n = -n;
  vec4 base = draw.color;
  if (has(kTextured)) base *= texture(base_texture, in_uv);
  if (has(kGround)) {
    // Soft checker, 0.5 m tiles, with thin 1 m lines.
    vec2 cell = floor(in_world.xz * 2.0);
    float checker = mod(cell.x + cell.y, 2.0);
    base.rgb *= mix(0.82, 1.0, checker);
    vec2 line = abs(fract(in_world.xz + 0.5) - 0.5);
    base.rgb *= mix(0.7, 1.0, smoothstep(0.0, 0.012, min(line.x, line.y)));
  }
  vec3 l = -frame.key_dir.xyz;
  float ndl = max(dot(n, l), 0.0);
  float shadow = shadow_factor();
  vec3 color = base.rgb * (ambient_light(n) + frame.key_color.rgb * ndl * shadow);
  if (has(kGlossy) || has(kSelected)) {
    vec3 v = normalize(frame.camera_pos.xyz - in_world);
    if (has(kGlossy)) {
      float spec = pow48(max(dot(n, normalize(l + v)), 0.0)) * 0.25 * ndl;
      color += frame.key_color.rgb * spec * shadow;
    }
    if (has(kSelected)) {
      float rim = 1.0 - max(dot(n, v), 0.0);
      rim *= rim;
      color = mix(color, vec3(1.0, 0.72, 0.12), 0.25) + vec3(1.0, 0.75, 0.15) * (0.15 + 1.2 * rim);
    }
  }
  color = tonemap(color);
  if (has(kGround)) {
    // Fade into the background towards the edge, so the ground has no hard horizon.
    float edge = length(in_world.xz) / max(frame.params.y, 1.0);
    color = mix(color, frame.background.rgb, smoothstep(0.55, 1.0, edge));
  }
  out_color = vec4(gamma_encode(color), base.a);
}
