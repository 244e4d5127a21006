#version 330 core
// A glTF node's mesh, drawn rigidly at the node's world transform (no skinning, no
// morphing): one draw per meshed object, its world matrix a uniform.
uniform mat4 u_vp;           // view-projection
uniform mat4 u_model;        // the node's world T·R·S
uniform mat3 u_normal;       // inverse transpose of u_model's 3x3 (non-uniform scale)
uniform float u_depth_bias;  // as the darts: in front of the curve the node sits on

in vec3 in_pos;     // node-local position
in vec3 in_normal;  // the triangle's face normal, node-local
in vec3 in_color;   // the material's base colour factor (sRGB-encoded)

out vec3 v_normal;
out vec3 v_color;

void main() {
    vec4 c = u_vp * (u_model * vec4(in_pos, 1.0));
    c.z -= u_depth_bias * c.w;
    gl_Position = c;
    v_normal = u_normal * in_normal;
    v_color = in_color;
}
