// Shared by every program, after the generated defines (METHOD_*, DISPLAY_*, LIGHTING_*,
// TONE_MAP_*, *_BINDING): constants, tolerances, sRGB, tone curves and the frame's parameters.

const float PI = 3.14159265358979;

// Tolerances.
const float GRAZING_EPSILON = 1e-6;   // a view ray this close to parallel to the plane sees nothing
const float HORIZON_EPSILON = 1e-4;   // a light this close to the horizon is below it
const float PARALLEL_EPSILON = 1e-4;  // a ray this close to parallel to a tangent plane misses it
const float NORMAL_EPSILON = 1e-6;    // shorter normals (no data) count as the plane's +z
const float SECANT_TOLERANCE = 1e-5;  // a secant step this close to the surface has converged

// Every per-frame parameter, one std140 block filled by one upload (Renderer.cpp's FrameBlock
// mirrors it member for member).
layout(std140, binding = FRAME_BLOCK_BINDING) uniform FrameParameters {
    mat4 u_viewProj;
    mat4 u_invViewProj;
    mat3 u_worldToProbe;
    vec3 u_sh[9];  // SH9 radiance coefficients, probe frame
    vec3 u_eye;
    float u_aspect;  // H/W
    vec4 u_light;    // w = 0: direction toward the light; w = 1: position
    vec3 u_lightColor;
    float u_depthScale;
    vec3 u_background;  // linear, where no relief is
    float u_shadowEpsilon;
    vec2 u_offset;  // the target rectangle, in pixels
    vec2 u_size;
    float u_ambient;
    float u_specular;
    float u_shininess;
    float u_exposureScale;  // 2^EV
    int u_linearSteps;
    int u_binarySteps;
    int u_secantSteps;
    int u_iterations;
    int u_coneSteps;
    int u_lightCount;
    int u_display;   // DISPLAY_*
    int u_lighting;  // LIGHTING_*
    int u_toneMap;   // TONE_MAP_*
    bool u_tiling;
    bool u_shadows;
    bool u_hasColor;
    bool u_envBackground;  // draw the probe where no relief is
    int u_grazingLinearSteps;  // > 0: adaptive linear steps, this many at grazing incidence; 0: fixed
    bool u_filtering;          // depth search at the footprint's level of detail (ALGORITHMS.md §3.10)
    bool u_hasMask;            // a geometry image's hole mask is bound (MASK_UNIT)
    bool u_horizonShadows;     // light sets: shadows from the horizon map (HORIZON_UNIT), not marched
    int u_horizonSectors;      // its azimuth sectors S (S/4 RGBA layers)
};

vec3 srgbEncode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

vec3 srgbDecode(vec3 c) { return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c)); }

// The tone curve `curve` (TONE_MAP_*); TONE_MAP_CLAMP leaves values for the caller's clamp.
vec3 toneCurve(vec3 c, int curve) {
    if (curve == TONE_MAP_REINHARD) return c / (1.0 + c);
    if (curve == TONE_MAP_ACES)  // Narkowicz's fit
        return clamp((c * (2.51 * c + 0.03)) / (c * (2.43 * c + 0.59) + 0.14), 0.0, 1.0);
    return c;
}
