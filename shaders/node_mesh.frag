#version 330 core
// Flat, two-sided Lambert with a key light and ambient, as the darts (shaders/mesh.frag);
// the underside a little darker. Edges are smoothed by the objects' MSAA layer.
uniform vec3 u_light;   // unit vector towards the light, world space

in vec3 v_normal;
in vec3 v_color;
out vec4 f_color;

void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    float diffuse = abs(dot(n, u_light));
    float side = gl_FrontFacing ? 1.0 : 0.8;
    f_color = vec4(v_color * (0.45 + 0.55 * diffuse) * side, 1.0);
}
