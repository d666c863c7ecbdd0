#version 450
// Key light with a shadow map, hemisphere ambient, a little specular; checker ground;
// a rim glow on the selected object. Output is gamma-encoded into a UNORM target.
layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;

layout(set = 0, binding = 0) uniform Frame {
  mat4 view_proj;
  mat4 light_view_proj;
  vec4 camera_pos;
  vec4 key_dir;
  vec4 key_color;
  vec4 sky;
  vec4 ground;
  vec4 background;
  vec4 params;
} frame;
layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;
layout(set = 1, binding = 0) uniform sampler2D base_texture;

layout(push_constant) uniform Draw {
  mat4 model;
  vec4 color;
  ivec4 info;
} draw;

layout(location = 0) out vec4 out_color;

float shadow_factor(vec3 world, float ndl) {
  vec4 p = frame.light_view_proj * vec4(world, 1.0);
  vec3 ndc = p.xyz / p.w;
  vec2 uv = ndc.xy * 0.5 + 0.5;
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || ndc.z > 1.0) return 1.0;
  float bias = 0.0015 + 0.003 * (1.0 - ndl);
  // One tap: the linear-filtered comparison sampler already blends 2x2 texels (cheap PCF,
  // which matters on CPU rasterisers such as lavapipe).
  return texture(shadow_map, vec3(uv, ndc.z - bias));
}

vec3 tonemap(vec3 x) {
  // Narkowicz's ACES fit: keeps highlights from clipping to flat white.
  return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

void main() {
  int flags = draw.info.y;
  vec3 n = normalize(in_normal);
  if (!gl_FrontFacing) n = -n;
  vec4 base = draw.color * texture(base_texture, in_uv);
  if ((flags & 2) != 0) {
    // Ground: soft checker, 0.5 m tiles, with thin 1 m lines.
    vec2 cell = floor(in_world.xz * 2.0);
    float checker = mod(cell.x + cell.y, 2.0);
    base.rgb *= mix(0.82, 1.0, checker);
    vec2 line = abs(fract(in_world.xz + 0.5) - 0.5);
    base.rgb *= mix(0.7, 1.0, smoothstep(0.0, 0.012, min(line.x, line.y)));
  }
  vec3 l = -normalize(frame.key_dir.xyz);
  vec3 v = normalize(frame.camera_pos.xyz - in_world);
  float ndl = max(dot(n, l), 0.0);
  float shadow = shadow_factor(in_world, ndl);
  vec3 ambient = mix(frame.ground.rgb, frame.sky.rgb, n.y * 0.5 + 0.5);
  vec3 h = normalize(l + v);
  float spec = pow(max(dot(n, h), 0.0), 48.0) * 0.25 * ndl;
  vec3 color = base.rgb * (ambient + frame.key_color.rgb * ndl * shadow) + frame.key_color.rgb * spec * shadow;
  if ((flags & 4) != 0) {
    float rim = pow(1.0 - max(dot(n, v), 0.0), 2.0);
    color = mix(color, vec3(1.0, 0.72, 0.12), 0.25) + vec3(1.0, 0.75, 0.15) * (0.15 + 1.2 * rim);
  }
  color = tonemap(color);
  if ((flags & 2) != 0) {
    // Fade the ground into the background towards its edge, so it has no hard horizon.
    float edge = length(in_world.xz) / max(frame.params.y, 1.0);
    color = mix(color, pow(frame.background.rgb, vec3(2.2)), smoothstep(0.55, 1.0, edge));
  }
  out_color = vec4(pow(color, vec3(1.0 / 2.2)), base.a);
}
