#version 330 core
// Lit faces. The normal is the face's own, from screen-space derivatives of
// the world position: flat shading shows the facets (what users watch while
// remeshing) and needs no normal buffer that every remesh would invalidate.
// MeshRenderer compiles one program per mode: MODE is 0 colors, 1 grey, 2
// heatmap, 3 ghost, 4 wire only, and WIRE is defined with wire.geom. Constant
// modes leave llvmpipe's fragment code only what the mode draws (no branches
// run masked, no edge varying to interpolate without wires).
#ifndef MODE
#error MODE is defined by MeshRenderer
#endif

in Surface {
  vec3 world;
  vec3 color;
  float scalar;
#ifdef WIRE
  noperspective vec3 edge;
#endif
} fs_in;

uniform vec4 u_eye;             // camera center (w = 1) or, orthographic, direction to it (w = 0)
uniform sampler2D u_colormap;   // 256 x 1 RGB
uniform vec2 u_heat_range;      // (min, 1 / (max - min))
uniform vec4 u_ghost_color;
uniform vec3 u_wire_color;

out vec4 frag_color;

const vec3 kGrey = vec3(0.72);
const vec3 kKeyLight = vec3(0.3, 0.85, 0.45);  // world space, from above front

vec3 face_normal(vec3 to_eye) {
  vec3 n = normalize(cross(dFdx(fs_in.world), dFdy(fs_in.world)));
  return dot(n, to_eye) < 0.0 ? -n : n;  // two-sided: open meshes show their inside lit
}

// Ambient + headlight + a world key light; `strength` scales the diffuse part
// (the heatmap is lit lightly so its colors stay readable against the legend).
float lighting(vec3 n, vec3 to_eye, float strength) {
  float head = max(dot(n, to_eye), 0.0);
  float key = max(dot(n, normalize(kKeyLight)), 0.0);
  float diffuse = 0.7 * head + 0.3 * key;
  return (1.0 - strength) + strength * diffuse;
}

// 1 within a quarter pixel of an edge, fading to 0 one pixel away.
float wire_coverage() {
#ifdef WIRE
  float d = min(fs_in.edge.x, min(fs_in.edge.y, fs_in.edge.z));
  return 1.0 - smoothstep(0.25, 1.0, d);
#else
  return 0.0;
#endif
}

vec3 surface_color(vec3 n, vec3 to_eye) {
  if (MODE == 2) {
    float t = clamp((fs_in.scalar - u_heat_range.x) * u_heat_range.y, 0.0, 1.0);
    vec3 c = texture(u_colormap, vec2((t * 255.0 + 0.5) / 256.0, 0.5)).rgb;
    return c * lighting(n, to_eye, 0.25);
  }
  vec3 base = MODE == 0 ? fs_in.color : kGrey;
  vec3 lit = base * lighting(n, to_eye, 0.75);
  vec3 h = normalize(to_eye + normalize(kKeyLight));
  float specular = 0.12 * pow(max(dot(n, h), 0.0), 32.0);
  return min(lit + specular, vec3(1.0));
}

void main() {
  if (MODE == 4) {  // wires over an earlier depth pass, blended
    float w = wire_coverage();
    if (w <= 0.0) discard;
    frag_color = vec4(u_wire_color, w);
    return;
  }
  vec3 to_eye = normalize(u_eye.xyz - fs_in.world * u_eye.w);
  vec3 n = face_normal(to_eye);
  if (MODE == 3) {
    frag_color = vec4(u_ghost_color.rgb * lighting(n, to_eye, 0.2), u_ghost_color.a);
    return;
  }
  frag_color = vec4(mix(surface_color(n, to_eye), u_wire_color, wire_coverage()), 1.0);
}
