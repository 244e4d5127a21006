#version 330 core
// Instanced screen-space quads: point markers (dir = 0, axis aligned) and tick marks
// (dir = the curve tangent; the mark lies across the projected tangent).
uniform mat4 u_mvp;
uniform vec2 u_viewport;
uniform float u_depth_bias;

in vec2 in_corner;        // per vertex, in {-1, 1}^2
in vec3 in_center;        // per instance, world (or model) space
in vec3 in_dir;
in vec2 in_size;          // half extents in pixels: across, along
in vec4 in_color;
in float in_shape;        // 0 disc, 1 rectangle, 2 diamond, 3 ring

out vec4 v_color;
out vec2 v_local;         // pixels from the centre, in the quad's own axes
flat out vec2 v_size;
flat out float v_shape;

void main() {
    vec4 c = u_mvp * vec4(in_center, 1.0);
    if (c.w <= 0.0) {  // behind the eye: not drawn
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        v_color = vec4(0.0);
        v_local = vec2(0.0);
        v_size = vec2(0.0);
        v_shape = 0.0;
        return;
    }
    vec2 ax = vec2(1.0, 0.0);
    vec2 ay = vec2(0.0, 1.0);
    if (dot(in_dir, in_dir) > 0.0) {
        // derivative of the projection along dir: where the tangent points on screen
        vec4 dc = u_mvp * vec4(in_dir, 0.0);
        vec2 ds = (dc.xy * c.w - c.xy * dc.w) * u_viewport;
        float l = length(ds);
        ay = l > 1e-9 ? ds / l : vec2(0.0, 1.0);
        ax = vec2(ay.y, -ay.x);
    }
    vec2 reach = in_size + 1.0;
    vec2 local = in_corner * reach;
    vec2 offset = local.x * ax + local.y * ay;
    c.xy += offset / (0.5 * u_viewport) * c.w;
    c.z -= u_depth_bias * c.w;
    gl_Position = c;
    v_color = in_color;
    v_local = local;
    v_size = in_size;
    v_shape = in_shape;
}
