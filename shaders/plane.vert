// The macro-surface plane of ALGORITHMS.md §1: width 1, height = aspect (H/W), centred, normal +z.
// Drawn as a 4-vertex triangle strip without vertex buffers.
// u_viewProj and u_aspect come from the frame block (common.glsl).
out vec2 v_uv;
out vec3 v_world;

void main() {
    vec2 uv = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
    v_uv = uv;
    v_world = vec3(uv.x - 0.5, (uv.y - 0.5) * u_aspect, 0.0);
    gl_Position = u_viewProj * vec4(v_world, 1.0);
}
