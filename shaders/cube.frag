#version 330 core
// Lambert shading under one directional light plus ambient, and darker edges
// so that the faces of even the dark cubes stay distinguishable.

uniform vec3 u_color;
uniform vec3 u_edge_color;
uniform vec3 u_light_direction;  // world space, towards the light, unit length
uniform float u_ambient;
uniform float u_edge_width;      // in unit-cube coordinates

in vec3 v_normal;
in vec3 v_local;

out vec4 f_color;

void main() {
    vec3 normal = normalize(v_normal);
    // Two-sided diffuse plus a weaker fill from the opposite side, so that no
    // face goes flat black.
    float key = max(dot(normal, u_light_direction), 0.0);
    float fill = 0.35 * max(dot(normal, -u_light_direction), 0.0);
    vec3 shaded = u_color * (u_ambient + (1.0 - u_ambient) * (key + fill));
    // On a face one coordinate is +-0.5; near an edge a second one is too.
    vec3 near_side = step(vec3(0.5 - u_edge_width), abs(v_local));
    float edge = step(1.5, near_side.x + near_side.y + near_side.z);
    f_color = vec4(mix(shaded, u_edge_color, edge), 1.0);
}
