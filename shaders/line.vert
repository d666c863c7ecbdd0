#version 450
// Debug lines: world-space positions with a colour per vertex.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec4 in_color;
layout(set = 0, binding = 0) uniform Frame {
  mat4 view_proj;
} frame;
layout(location = 0) out vec4 out_color;
void main() {
  out_color = in_color;
  gl_Position = frame.view_proj * vec4(in_position, 1.0);
}
