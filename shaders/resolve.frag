#version 330 core
// Composite the (resolved) 3-D layer, premultiplied colour over transparent black, pixel
// for pixel; blend ONE, ONE_MINUS_SRC_ALPHA puts it over what the target holds.
uniform sampler2D u_layer;
out vec4 f_color;

void main() {
    f_color = texelFetch(u_layer, ivec2(gl_FragCoord.xy), 0);
}
