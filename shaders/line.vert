#version 330 core
// Thick lines as screen-space quads: every polyline point is drawn twice (side = -1, +1)
// and pushed sideways in pixels, so the width is constant on screen (glLineWidth > 1
// is not available in a core profile). Joins are mitred from the previous/next points.
const float MITER_LIMIT = 1.5;  // sharp corners get a shorter, slightly thinner tip
uniform mat4 u_mvp;
uniform vec2 u_viewport;     // framebuffer size in pixels
uniform float u_depth_bias;  // pulls the line towards the eye (fraction of clip w)

in vec3 in_pos;
in vec3 in_prev;
in vec3 in_next;
in float in_side;
in float in_width;           // pixels
in vec4 in_color;

out vec4 v_color;
out float v_edge;            // signed distance from the centre line, pixels
out float v_half;            // half the line width, pixels

vec2 to_screen(vec4 c) {
    return c.xy / max(c.w, 1e-6) * 0.5 * u_viewport;
}

// A point behind the eye slides along its segment to just in front of it, so long lines
// (the grid) that pass beside the camera stay straight instead of flipping through it.
vec4 clip_front(vec4 c, vec4 other) {
    const float EPS = 1e-5;
    if (c.w >= EPS || other.w < EPS) return c;
    float k = (EPS - c.w) / (other.w - c.w);
    return mix(c, other, k);
}

void main() {
    vec4 cp = u_mvp * vec4(in_prev, 1.0);
    vec4 cn = u_mvp * vec4(in_next, 1.0);
    vec4 c = u_mvp * vec4(in_pos, 1.0);
    c = clip_front(c, cn.w > cp.w ? cn : cp);
    cp = clip_front(cp, c);
    cn = clip_front(cn, c);
    vec2 s = to_screen(c);
    vec2 sp = to_screen(cp);
    vec2 sn = to_screen(cn);
    vec2 d_in = s - sp;
    vec2 d_out = sn - s;
    float l_in = length(d_in);
    float l_out = length(d_out);
    d_in = l_in > 1e-6 ? d_in / l_in : (l_out > 1e-6 ? d_out / l_out : vec2(1.0, 0.0));
    d_out = l_out > 1e-6 ? d_out / l_out : d_in;
    vec2 t = d_in + d_out;
    float lt = length(t);
    t = lt > 1e-6 ? t / lt : d_in;
    vec2 n = vec2(-t.y, t.x);
    vec2 n_in = vec2(-d_in.y, d_in.x);
    float miter = 1.0 / max(dot(n, n_in), 1.0 / MITER_LIMIT);
    float half_w = 0.5 * in_width;
    float reach = half_w + 1.0;  // one pixel of feather for the anti-aliased edge
    vec2 offset = n * (in_side * reach * miter);
    c.xy += offset / (0.5 * u_viewport) * c.w;
    c.z -= u_depth_bias * c.w;
    gl_Position = c;
    v_color = in_color;
    v_edge = in_side * reach;
    v_half = half_w;
}
