#version 330 core
// Wireframe in the face pass itself: each corner gets its screen-space
// distance to the opposite edge (twice the area over the edge length), so
// the interpolated minimum is the fragment's distance to the nearest edge in
// pixels. One pass of filled triangles instead of a line pass: llvmpipe
// draws polygon-mode lines several times slower, and the lines come out
// antialiased and never outside the faces.
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in Surface {
  vec3 world;
  vec3 color;
  float scalar;
  noperspective vec3 edge;
} gs_in[];

out Surface {
  vec3 world;
  vec3 color;
  float scalar;
  noperspective vec3 edge;
} gs_out;

uniform vec2 u_viewport_size;

void main() {
  vec2 p[3];
  bool behind = false;  // a corner behind the camera: the projection below is meaningless
  for (int i = 0; i < 3; ++i) {
    vec4 c = gl_in[i].gl_Position;
    behind = behind || c.w <= 1.0e-6;
    p[i] = 0.5 * u_viewport_size * c.xy / max(c.w, 1.0e-6);
  }
  vec2 a = p[1] - p[0], b = p[2] - p[0];
  float area2 = abs(a.x * b.y - a.y * b.x);
  vec3 lengths = vec3(length(p[2] - p[1]), length(p[2] - p[0]), length(p[1] - p[0]));
  vec3 h = area2 / max(lengths, vec3(1.0e-6));
  for (int i = 0; i < 3; ++i) {
    gl_Position = gl_in[i].gl_Position;
    gs_out.world = gs_in[i].world;
    gs_out.color = gs_in[i].color;
    gs_out.scalar = gs_in[i].scalar;
    vec3 e = vec3(0.0);
    e[i] = h[i];
    gs_out.edge = behind ? vec3(1.0e4) : e;
    EmitVertex();
  }
  EndPrimitive();
}
