#version 330 core
// Two-sided Lambert with a key light and ambient; the underside is a little darker.
uniform vec3 u_color;
uniform vec3 u_light;   // unit vector towards the light, world space

in vec3 v_normal;
in float v_tint;
out vec4 f_color;

void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    float diffuse = abs(dot(n, u_light));
    vec3 base = mix(u_color, vec3(1.0), v_tint);
    float side = gl_FrontFacing ? 1.0 : 0.8;
    f_color = vec4(base * (0.45 + 0.55 * diffuse) * side, 1.0);
}
