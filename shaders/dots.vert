#version 330 core
// Frame dots, all objects in one instanced draw: a dot is drawn only every u_stride
// frames (so drawn dots stay apart on screen) unless it lies in its object's window of
// arc length around the current time (u_window[object]: two intervals a0..a1, b0..b1),
// where every frame's dot is drawn larger and brighter. Colour: plain or by speed.
const int MAX_WINDOWS = 64;
uniform mat4 u_mvp;
uniform vec2 u_viewport;
uniform int u_stride;
uniform float u_radius;
uniform float u_near_radius;
uniform vec4 u_color;
uniform vec4 u_near_color;
uniform bool u_by_speed;
uniform vec4 u_window[MAX_WINDOWS];

in vec2 in_corner;
in vec3 in_center;
in float in_frame;
in float in_object;
in float in_s;
in float in_speed;

out vec4 v_color;
out vec2 v_local;
flat out vec2 v_size;
flat out float v_shape;

vec3 speed_color(float f) {
    // slow blue -> green -> fast red
    vec3 slow = vec3(0.25, 0.55, 1.0), mid = vec3(0.35, 0.95, 0.55), fast = vec3(1.0, 0.35, 0.25);
    return f < 0.5 ? mix(slow, mid, f * 2.0) : mix(mid, fast, f * 2.0 - 1.0);
}

void main() {
    int obj = int(in_object + 0.5);
    bool near = false;
    if (obj < MAX_WINDOWS) {
        vec4 w = u_window[obj];
        near = (in_s >= w.x && in_s <= w.y) || (in_s >= w.z && in_s <= w.w);
    }
    bool shown = near || (int(in_frame + 0.5) % max(u_stride, 1)) == 0;
    vec4 c = u_mvp * vec4(in_center, 1.0);
    v_shape = 0.0;
    if (!shown || c.w <= 0.0) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        v_color = vec4(0.0);
        v_local = vec2(0.0);
        v_size = vec2(0.0);
        return;
    }
    float r = near ? u_near_radius : u_radius;
    vec4 base = u_by_speed ? vec4(speed_color(clamp(in_speed, 0.0, 1.0)), 1.0) : u_color;
    v_color = near ? mix(base, u_near_color, 0.55) : base;
    vec2 local = in_corner * (r + 1.0);
    c.xy += local / (0.5 * u_viewport) * c.w;
    gl_Position = c;
    v_local = local;
    v_size = vec2(r);
}
