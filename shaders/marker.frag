#version 330 core
// A round marker: the square point cut to its inscribed circle, with a dark
// rim so light markers stay visible on light surfaces and a one-pixel soft
// edge against aliasing.
in vec4 v_color;

uniform float u_point_size;

out vec4 frag_color;

void main() {
  float r = length(gl_PointCoord * 2.0 - 1.0);  // 0 at the center, 1 on the circle
  if (r > 1.0) discard;
  float pixel = 2.0 / max(u_point_size, 1.0);    // one pixel in units of r
  float rim = smoothstep(1.0 - 1.8 * pixel, 1.0 - 1.2 * pixel, r);
  float edge = 1.0 - smoothstep(1.0 - pixel, 1.0, r);
  vec3 color = mix(v_color.rgb, v_color.rgb * 0.25, rim);
  frag_color = vec4(color, v_color.a * edge);
}
