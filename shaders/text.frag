#version 330 core
uniform sampler2D u_atlas;  // coverage in the red channel
in vec2 v_uv;
in vec4 v_color;
out vec4 f_color;

void main() {
    float coverage = texture(u_atlas, v_uv).r;
    if (coverage <= 0.0) discard;
    f_color = vec4(v_color.rgb, v_color.a * coverage);
}
