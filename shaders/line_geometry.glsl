#version 330 core
// Core profile has no wide lines (glLineWidth > 1 is an error in a
// forward-compatible context), so every segment of the line strip becomes a
// screen-aligned quad u_width pixels wide.

layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;

uniform vec2 u_viewport;         // framebuffer size in pixels
uniform float u_width;           // line width in pixels

void main() {
    vec4 a = gl_in[0].gl_Position;
    vec4 b = gl_in[1].gl_Position;
    // A segment crossing the eye plane cannot be drawn in screen space; the
    // framing keeps the scene in front of the camera, so just drop it.
    if (a.w <= 0.0 || b.w <= 0.0) return;
    vec2 sa = a.xy / a.w * u_viewport;
    vec2 sb = b.xy / b.w * u_viewport;
    vec2 direction = sb - sa;
    float len = length(direction);
    direction = len > 1e-6 ? direction / len : vec2(1.0, 0.0);
    // Offsets in NDC: half width in pixels -> times 2 / viewport, and extend
    // the ends by half a width so consecutive segments overlap at the joints.
    vec2 normal = vec2(-direction.y, direction.x) * u_width / u_viewport;
    vec2 along = direction * u_width / u_viewport;
    gl_Position = vec4((a.xy / a.w - along + normal) * a.w, a.zw); EmitVertex();
    gl_Position = vec4((a.xy / a.w - along - normal) * a.w, a.zw); EmitVertex();
    gl_Position = vec4((b.xy / b.w + along + normal) * b.w, b.zw); EmitVertex();
    gl_Position = vec4((b.xy / b.w + along - normal) * b.w, b.zw); EmitVertex();
    EndPrimitive();
}
