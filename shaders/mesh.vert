// The macrostructure (ALGORITHMS.md §7): an indexed triangle mesh with a tangent frame and a
// uv-to-world scale per vertex; the plane is a two-triangle mesh of the same kind
// (x = u − 0.5, y = (v − 0.5)·aspect, z = 0, T = +x, N = +z). u_viewProj comes from the frame block.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec3 a_normal;
layout(location = 3) in vec4 a_tangent;  // w = handedness
layout(location = 4) in float a_uvToWorld;
layout(location = 5) in vec3 a_curvature;  // shape operator (K_tt, K_tb, K_bb), 1 / world units

out vec2 v_uv;
out vec3 v_world;
out vec3 v_normal;
out vec4 v_tangent;
out float v_uvToWorld;
out vec3 v_curvature;

void main() {
    v_uv = a_uv;
    v_world = a_position;
    v_normal = a_normal;
    v_tangent = a_tangent;
    v_uvToWorld = a_uvToWorld;
    v_curvature = a_curvature;
    gl_Position = u_viewProj * vec4(a_position, 1.0);
}
