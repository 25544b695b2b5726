#version 330 core
// Vertex color times the bound texture (font atlas or an image).
in vec2 v_uv;
in vec4 v_color;

uniform sampler2D u_texture;

out vec4 frag_color;

void main() { frag_color = v_color * texture(u_texture, v_uv); }
