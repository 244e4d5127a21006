#version 330 core
// The moving objects, all in one instanced draw: flat-shaded triangles, each instance
// posed by its own model matrix (rotation and uniform scale, then translation).
uniform mat4 u_vp;           // view-projection
uniform float u_depth_bias;  // drawn over the curve it sits on
uniform vec3 u_eye;          // world space: which copy of the triangles is drawn

in vec3 in_pos;
in vec3 in_normal;
in float in_tint;   // 0 = object colour, 1 = white
in vec3 in_bary;    // barycentric corner (1,0,0), (0,1,0) or (0,0,1)
in vec3 in_edges;   // 1 where the edge opposite that corner is on the silhouette
in float in_order;  // 0: the copy ordered bottom to top, 1: top to bottom
in mat4 in_model;   // per instance
in vec3 in_color;   // per instance

out vec3 v_normal;
out float v_tint;
out vec3 v_bary;
out vec3 v_color;
flat out vec3 v_edges;

void main() {
    // far to near without a depth buffer: bottom to top seen from above the wings, the
    // reverse from below; the other copy is moved out of the clip volume (not drawn)
    bool above = dot(u_eye - in_model[3].xyz, mat3(in_model)[1]) >= 0.0;
    if ((in_order > 0.5) == above) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        v_normal = vec3(0.0, 1.0, 0.0);
        v_tint = 0.0;
        v_bary = in_bary;
        v_color = in_color;
        v_edges = in_edges;
        return;
    }
    vec4 c = u_vp * (in_model * vec4(in_pos, 1.0));
    c.z -= u_depth_bias * c.w;
    gl_Position = c;
    v_normal = mat3(in_model) * in_normal;  // rotation and uniform scale only
    v_tint = in_tint;
    v_bary = in_bary;
    v_color = in_color;
    v_edges = in_edges;
}
