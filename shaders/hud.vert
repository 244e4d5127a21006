#version 330 core
// A pixel-exact textured rectangle (HUD text), rect given in pixels from the top left.
uniform vec4 u_rect;      // x, y, width, height in pixels, origin top left
uniform vec2 u_viewport;
uniform vec2 u_uv_scale;    // the part of the texture holding the panel

in vec2 in_corner;        // {0, 1}^2
out vec2 v_uv;

void main() {
    vec2 px = u_rect.xy + in_corner * u_rect.zw;
    vec2 ndc = vec2(px.x / u_viewport.x * 2.0 - 1.0, 1.0 - px.y / u_viewport.y * 2.0);
    gl_Position = vec4(ndc, 0.0, 1.0);
    v_uv = in_corner * u_uv_scale;  // texture row 0 is the image's top row
}
