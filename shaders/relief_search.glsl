// Searches along a ray through the relief volume: p(t) = entry + t * step at depth t in [0,1].
// Each function mirrors core/ReliefSearch.cpp step for step, for a given linear step count (the
// CPU twin takes the count; linearStepsFor is adaptiveLinearSteps of core/project/RenderSettings).
// Step counts and u_aspect come from the frame block (common.glsl).
layout(binding = DEPTH_UNIT) uniform sampler2D u_depth;  // mean-filtered mip chain, read at g_depthLod
layout(binding = CONE_UNIT) uniform sampler2D u_cone;  // cone ratios (plane widths per unit depth), nearest filter

// Depth fetches made so far by this fragment (for the hit-steps heat map).
int g_fetches = 0;

#define CONE_METHOD (METHOD == METHOD_CONE || METHOD == METHOD_CONE_CONSERVATIVE || METHOD == METHOD_CONE_SECANT)

// The pixel's footprint (ALGORITHMS.md §3.10): the uv derivatives of its entry point on the
// plane, fixed once per pixel. Every filtered lookup of the pixel uses it, never the derivatives
// of a hit point (which jump where the relief occludes itself).
vec2 g_footprintDx = vec2(0.0), g_footprintDy = vec2(0.0);
bool g_footprintSet = false;
// The level of the depth pyramid every depth fetch of the pixel reads, so that the view ray and
// its shadow rays search the same surface. Level 0 with filtering off, before the footprint is
// known, and always for the cone methods, whose cones bound level 0 only.
float g_depthLod = 0.0;

// GL's isotropic rule: log2 of the longer side of the footprint in texels of a `size` texture;
// <= 0 where a texel covers a pixel or more.
float footprintLod(vec2 size) {
    vec2 a = g_footprintDx * size, b = g_footprintDy * size;
    return 0.5 * log2(max(dot(a, a), dot(b, b)));
}

void setFootprintFrom(vec2 dx, vec2 dy) {
    g_footprintDx = dx;
    g_footprintDy = dy;
    g_footprintSet = true;
    g_depthLod = u_filtering && !CONE_METHOD ? max(0.0, footprintLod(vec2(textureSize(u_depth, 0)))) : 0.0;
}

// Called by main() first, in uniform control flow, with the entry point's uv.
void setFootprint(vec2 entryUV) { setFootprintFrom(dFdx(entryUV), dFdy(entryUV)); }

// A colour or normal lookup at `uv` filtered over the pixel's footprint: trilinear where the
// footprint spans more than a texel; plain bilinear on level 0 where a texel covers the pixel
// and with filtering off (exactly the unfiltered lookup). Before setFootprint(): texture().
vec4 footprintTexture(sampler2D s, vec2 uv) {
    if (!g_footprintSet) return texture(s, uv);
    if (!u_filtering || footprintLod(vec2(textureSize(s, 0))) <= 0.0) return textureLod(s, uv, 0.0);
    return textureGrad(s, uv, g_footprintDx, g_footprintDy);
}

float depthAt(vec2 uv) {
    ++g_fetches;
    return textureLod(u_depth, uv, g_depthLod).r;
}

// Linear steps of a ray with uv step `stepUV` (ALGORITHMS.md §3.7): fixed, or mix(grazing,
// normal, cos θ) rounded, θ the ray's angle from the normal (tan θ = its horizontal travel per
// unit of depth scale). Mirrors adaptiveLinearSteps (core/project/RenderSettings.hpp).
int linearStepsFor(vec2 stepUV) {
    if (u_grazingLinearSteps <= 0) return u_linearSteps;
    float tanTheta = length(vec2(stepUV.x, stepUV.y * u_aspect)) / u_depthScale;
    float cosTheta = inversesqrt(1.0 + tanTheta * tanTheta);
    return max(1, int(mix(float(u_grazingLinearSteps), float(u_linearSteps), cosTheta) + 0.5));
}

// Curved rays (ALGORITHMS.md §7): on a curved macrostructure the view ray, straight in the
// entry point's tangent frame, meets the relief volume at uv = entry + t·Δ + t²·g_rayCurveUV and
// at relief depth t − t²·g_rayBend, to second order in the curvature. Zero (the plane, shadow
// rays): the straight ray of §3.1 exactly.
vec2 g_rayCurveUV = vec2(0.0);
float g_rayBend = 0.0;

vec2 rayUV(vec2 entry, vec2 stepUV, float t) { return entry + t * stepUV + (t * t) * g_rayCurveUV; }

// f <= 0: the point is inside the solid.
float gapAt(vec2 entry, vec2 stepUV, float t) { return depthAt(rayUV(entry, stepUV, t)) - (t - (t * t) * g_rayBend); }

// Samples t = i/N, i = 0..N; the first inside is tInside, the sample before it tAbove.
void linearSearch(vec2 entry, vec2 stepUV, int steps, out float tAbove, out float tInside) {
    tAbove = 0.0;
    tInside = 1.0;
    float n = float(steps);
    for (int i = 0; i <= steps; ++i) {
        float t = float(i) / n;
        if (gapAt(entry, stepUV, t) <= 0.0) {
            tInside = t;
            tAbove = i > 0 ? float(i - 1) / n : 0.0;
            return;
        }
    }
}

float binaryRefine(vec2 entry, vec2 stepUV, float lo, float hi) {
    for (int i = 0; i < u_binarySteps; ++i) {
        float mid = 0.5 * (lo + hi);
        if (gapAt(entry, stepUV, mid) <= 0.0) hi = mid;
        else lo = mid;
    }
    return 0.5 * (lo + hi);
}

// Secant steps keeping one bound above (f > 0) and one inside (f <= 0).
float secantRefine(vec2 entry, vec2 stepUV, float ta, float tb) {
    if (tb <= ta) return tb;
    float fa = gapAt(entry, stepUV, ta);
    float fb = gapAt(entry, stepUV, tb);
    float t = tb;
    for (int i = 0; i < u_secantSteps; ++i) {
        float denom = fa - fb;
        if (denom <= 0.0) break;
        t = ta + fa * (tb - ta) / denom;
        float ft = gapAt(entry, stepUV, t);
        if (ft > 0.0) { ta = t; fa = ft; }
        else { tb = t; fb = ft; }
        if (abs(ft) < SECANT_TOLERANCE) break;
    }
    return t;
}

// Cone stepping (ALGORITHMS.md §3): from a point above the surface, advance by c*h/(rho + c), h the
// gap to the surface below, c the cone ratio there. Returns the bracket to refine. When the
// cone steps end above the surface, `fallback` linear steps carry on to the end of the volume.
void coneSteps(vec2 entry, vec2 stepUV, int fallback, out float tAbove, out float tInside) {
    float rho = length(vec2(stepUV.x, stepUV.y * u_aspect));
    float t = 0.0, prev = 0.0;
    bool inside = false;
    for (int i = 0; i < u_coneSteps; ++i) {
        float h = gapAt(entry, stepUV, t);
        if (h <= 0.0) { inside = true; break; }
        float c = texture(u_cone, rayUV(entry, stepUV, t)).r;
        ++g_fetches;
        float dt = rho + c > 0.0 ? c * h / (rho + c) : h;
        prev = t;
        t = min(t + dt, 1.0);
    }
    if (!inside) inside = gapAt(entry, stepUV, t) <= 0.0;
    if (inside) {
        tAbove = prev;
        tInside = t;
        return;
    }
    float dt = (1.0 - t) / float(fallback);
    tAbove = t;
    tInside = 1.0;
    for (int i = 1; i <= fallback; ++i) {
        float s = t + float(i) * dt;
        if (gapAt(entry, stepUV, s) <= 0.0) {
            tInside = s;
            tAbove = s - dt;
            return;
        }
    }
}

// The search of the searching methods; also reused, unchanged, for the shadow rays.
float searchRay(vec2 entry, vec2 stepUV) {
    // Without a footprint from main(), the view ray's entry gives it (its call is the first, in
    // uniform control flow: the derivatives are taken on every call, used by the first only).
    vec2 dx = dFdx(entry), dy = dFdy(entry);
    if (!g_footprintSet) setFootprintFrom(dx, dy);
    int steps = linearStepsFor(stepUV);
#if CONE_METHOD
    float ta, tb;
    coneSteps(entry, stepUV, steps, ta, tb);
    if (tb <= 0.0) return 0.0;
#if METHOD == METHOD_CONE_SECANT
    return secantRefine(entry, stepUV, ta, tb);
#else
    return binaryRefine(entry, stepUV, ta, tb);
#endif
#elif METHOD == METHOD_BINARY
    return binaryRefine(entry, stepUV, 0.0, 1.0);
#else
    float ta, tb;
    linearSearch(entry, stepUV, steps, ta, tb);
#if METHOD == METHOD_LINEAR
    return tb;
#elif METHOD == METHOD_RELIEF
    return tb > 0.0 ? binaryRefine(entry, stepUV, ta, tb) : 0.0;
#elif METHOD == METHOD_INTERVAL
    return tb > 0.0 ? secantRefine(entry, stepUV, ta, tb) : 0.0;
#else
    return tb;
#endif
#endif
}
