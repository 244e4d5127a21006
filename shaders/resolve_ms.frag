#version 330 core
// Resolve the multisampled objects' layer and composite it in one pass: the mean of the
// pixel's samples (premultiplied colour over transparent black), laid over the target
// with blend ONE, ONE_MINUS_SRC_ALPHA. A draw, not a blit: llvmpipe queues it after the
// layer's rendering instead of waiting for that rendering to finish.
uniform sampler2DMS u_layer;
uniform int u_samples;
out vec4 f_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 sum = vec4(0.0);
    for (int i = 0; i < u_samples; ++i) {
        sum += texelFetch(u_layer, p, i);
    }
    f_color = sum / float(u_samples);
}
