// Shared by mesh.vert and mesh.frag: frame uniforms, the draw's push constants, the variant,
// and the lighting model (key light, hemisphere ambient, ACES tone map, gamma 2.2).

// The variant is a specialization constant, so each pipeline carries only the code it runs
// (CPU rasterisers such as lavapipe execute both sides of every branch).
layout(constant_id = 0) const int kVariant = 0;
const int kTextured = 1;    // multiply by the base-colour texture
const int kGround = 2;      // checker ground that fades out at its edge
const int kSelected = 4;    // rim glow
const int kGlossy = 8;      // Blinn-Phong highlight (glTF roughness below 0.8)
const int kVertexLit = 16;  // matte, untextured: lighting per vertex, shadow per pixel

layout(set = 0, binding = 0) uniform Frame {
  mat4 view_proj;
  mat4 light_view_proj;
  vec4 camera_pos;
  vec4 key_dir;     // normalised, towards the scene
  vec4 key_color;   // intensity / pi
  vec4 sky;
  vec4 ground;
  vec4 background;  // linear
  vec4 params;      // x: shadow texel size, y: ground half size
} frame;

layout(push_constant) uniform Draw {
  mat4 model;
  vec4 color;
} draw;

bool has(int bit) { return (kVariant & bit) != 0; }

// Narkowicz's ACES fit: keeps highlights from clipping to flat white.
vec3 tonemap(vec3 x) {
  return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// x^(1/2.2) on [0, 1] from two square roots (least-squares fit, max error 1.03/255):
// three pow() calls per pixel were a tenth of the frame on lavapipe.
vec3 gamma_encode(vec3 x) {
  vec3 s = sqrt(x);
  return clamp(0.95499 * s + 0.09553 * sqrt(s) - 0.05114 * x, 0.0, 1.0);
}

vec3 ambient_light(vec3 n) { return mix(frame.ground.rgb, frame.sky.rgb, n.y * 0.5 + 0.5); }

// Depth bias against shadow acne, larger on surfaces at a grazing angle to the light.
float shadow_bias(float ndl) { return 0.0015 + 0.003 * (1.0 - ndl); }
