#version 330 core
// Mesh faces and the ghost: world position for the fragment's flat normal,
// the per-vertex color and the heatmap scalar. wire.geom, when in the
// program, fills in the edge distances; without it no edge is near.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_color;   // a constant attribute when the mesh has no colors
layout(location = 2) in float a_scalar; // a constant attribute when no scalar is uploaded

uniform mat4 u_view_projection;

out Surface {
  vec3 world;
  vec3 color;
  float scalar;
#ifdef WIRE
  noperspective vec3 edge;  // pixel distances to the three edges (wire.geom sets them)
#endif
} vs_out;

void main() {
  vs_out.world = a_position;
  vs_out.color = a_color;
  vs_out.scalar = a_scalar;
#ifdef WIRE
  vs_out.edge = vec3(1.0e4);
#endif
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
