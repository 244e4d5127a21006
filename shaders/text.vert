#version 330 core
// Text and panels as instanced pixel rectangles (top-left origin) textured from one
// coverage atlas; corners and atlas texels line up one to one.
uniform vec2 u_viewport;

in vec2 in_corner;   // {0, 1}^2
in vec4 in_rect;     // x, y, w, h in pixels, per instance
in vec4 in_uv;       // u0, v0, u1, v1 in the atlas
in vec4 in_color;    // straight alpha

out vec2 v_uv;
out vec4 v_color;

void main() {
    vec2 px = in_rect.xy + in_corner * in_rect.zw;
    gl_Position = vec4(px.x / u_viewport.x * 2.0 - 1.0, 1.0 - px.y / u_viewport.y * 2.0, 0.0, 1.0);
    v_uv = mix(in_uv.xy, in_uv.zw, in_corner);
    v_color = in_color;
}
