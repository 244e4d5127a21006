#version 330 core
// Signed distance to the marker's outline, one pixel of anti-aliasing ramp.
in vec4 v_color;
in vec2 v_local;
flat in vec2 v_size;
flat in float v_shape;
out vec4 f_color;

void main() {
    float d;
    if (v_shape < 0.5) {
        d = length(v_local) - v_size.x;
    } else if (v_shape < 1.5) {
        vec2 q = abs(v_local) - v_size;
        d = max(q.x, q.y);
    } else if (v_shape < 2.5) {
        d = (abs(v_local.x) + abs(v_local.y) - v_size.x) * 0.70710678;
    } else {
        float ring = max(1.5, 0.3 * v_size.x);
        d = abs(length(v_local) - (v_size.x - 0.5 * ring)) - 0.5 * ring;
    }
    float coverage = clamp(0.5 - d, 0.0, 1.0);
    if (coverage <= 0.0) discard;
    f_color = vec4(v_color.rgb, v_color.a * coverage);
}
