#version 330 core
// Two-sided Lambert with a key light and ambient; the underside is a little darker.
// Silhouette edges fade over one pixel (anti-aliasing that works without MSAA).
uniform vec3 u_light;   // unit vector towards the light, world space

in vec3 v_normal;
in vec3 v_color;   // the object's colour (per instance)
in float v_tint;
in vec3 v_bary;
flat in vec3 v_edges;
out vec4 f_color;

void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    float diffuse = abs(dot(n, u_light));
    vec3 base = mix(v_color, vec3(1.0), v_tint);
    float side = gl_FrontFacing ? 1.0 : 0.8;
    // pixels from each silhouette edge (shared edges never fade): a one-pixel ramp inside
    vec3 px = v_bary / max(fwidth(v_bary), vec3(1e-6));
    px = mix(vec3(1e6), px, v_edges);
    float coverage = clamp(min(min(px.x, px.y), px.z) + 0.5, 0.0, 1.0);
    f_color = vec4(base * (0.45 + 0.55 * diffuse) * side, coverage);
}
