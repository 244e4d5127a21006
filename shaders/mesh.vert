#version 330 core
// The moving objects, all in one instanced draw: flat-shaded triangles, each instance
// posed by its own model matrix (rotation and uniform scale, then translation).
uniform mat4 u_vp;           // view-projection
uniform float u_depth_bias;  // drawn over the curve it sits on

in vec3 in_pos;
in vec3 in_normal;
in float in_tint;   // 0 = object colour, 1 = white
in vec3 in_bary;    // barycentric corner (1,0,0), (0,1,0) or (0,0,1)
in vec3 in_edges;   // 1 where the edge opposite that corner is on the silhouette
in mat4 in_model;   // per instance
in vec3 in_color;   // per instance

out vec3 v_normal;
out float v_tint;
out vec3 v_bary;
out vec3 v_color;
flat out vec3 v_edges;

void main() {
    vec4 c = u_vp * (in_model * vec4(in_pos, 1.0));
    c.z -= u_depth_bias * c.w;
    gl_Position = c;
    v_normal = mat3(in_model) * in_normal;  // rotation and uniform scale only
    v_tint = in_tint;
    v_bary = in_bary;
    v_color = in_color;
    v_edges = in_edges;
}
