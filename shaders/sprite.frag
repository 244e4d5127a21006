#version 330 core
// Signed distance to the marker's edge, one pixel of anti-aliasing ramp. Shapes 10 and up
// are the same shapes (shape - 10) with a dark outline OUTLINE pixels wide inside the edge.
const float OUTLINE = 1.5;
const vec3 OUTLINE_COLOR = vec3(0.05, 0.05, 0.07);
in vec4 v_color;
in vec2 v_local;
flat in vec2 v_size;
flat in float v_shape;
out vec4 f_color;

void main() {
    bool outlined = v_shape > 9.5;
    float shape = outlined ? v_shape - 10.0 : v_shape;
    float d;
    if (shape < 0.5) {
        d = length(v_local) - v_size.x;
    } else if (shape < 1.5) {
        vec2 q = abs(v_local) - v_size;
        d = max(q.x, q.y);
    } else if (shape < 2.5) {
        d = (abs(v_local.x) + abs(v_local.y) - v_size.x) * 0.70710678;
    } else {
        float ring = max(1.5, 0.3 * v_size.x);
        d = abs(length(v_local) - (v_size.x - 0.5 * ring)) - 0.5 * ring;
    }
    float coverage = clamp(0.5 - d, 0.0, 1.0);
    if (coverage <= 0.0) discard;
    vec3 rgb = v_color.rgb;
    if (outlined) {
        // fill inside, outline in the last OUTLINE pixels (blended over one pixel)
        rgb = mix(v_color.rgb, OUTLINE_COLOR, clamp(d + OUTLINE + 0.5, 0.0, 1.0));
    }
    f_color = vec4(rgb, v_color.a * coverage);
}
