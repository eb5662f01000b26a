#version 330 core
// Instanced cubes: one instance per sample, its model matrix a per-instance
// mat4 attribute filled straight from getGLInterpolation(n, float32): each row
// there is column-major, and a mat4 attribute takes its four locations as the
// four columns, so no transpose is needed anywhere.

uniform mat4 u_view_projection;
uniform float u_size;            // cube edge length in world units

in vec3 in_position;             // unit cube corner, components +-0.5
in vec3 in_normal;
in mat4 in_model;                // per instance

out vec3 v_normal;               // world space
out vec3 v_local;                // position on the unit cube, for the edge lines

void main() {
    vec4 world = in_model * vec4(in_position * u_size, 1.0);
    // Rigid models: the rotation block is orthonormal, so it maps normals too.
    v_normal = mat3(in_model) * in_normal;
    v_local = in_position;
    gl_Position = u_view_projection * world;
}
