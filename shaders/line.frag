#version 330 core
// Coverage from the distance to the centre line: a one-pixel ramp at each edge.
in vec4 v_color;
in float v_edge;
in float v_half;
out vec4 f_color;

void main() {
    float coverage = clamp(v_half + 0.5 - abs(v_edge), 0.0, 1.0);
    if (coverage <= 0.0) discard;
    f_color = vec4(v_color.rgb, v_color.a * coverage);
}
