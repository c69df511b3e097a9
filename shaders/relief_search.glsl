// Searches along a ray through the relief volume: p(t) = entry + t * step at depth t in [0,1].
// Each function mirrors core/ReliefSearch.cpp step for step, for a given linear step count (the
// CPU twin takes the count; linearStepsFor is adaptiveLinearSteps of core/project/RenderSettings),
// except the cone methods' light-ray walks (cellMet, occludedUpward, occludedDownward): they have
// no CPU twin and are checked against exactly marched shadows (tests/render/tst_horizon_render).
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
// known, and always for the cone methods and maxmip, whose cones and pyramid bound level 0 only.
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
    g_depthLod = u_filtering && !CONE_METHOD && METHOD != METHOD_MAXMIP ? max(0.0, footprintLod(vec2(textureSize(u_depth, 0)))) : 0.0;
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

// A shadow ray only asks whether the surface is met before the shaded point: a search that
// reaches this t above the surface may stop and answer "no" (occludedBefore sets it; 2 = a view
// ray, searched to the end).
float g_searchStop = 2.0;

// Samples t = i/N, i = 0..N; the first inside is tInside, the sample before it tAbove.
// With a stop (a shadow ray), it ends once a sample at or past the stop was above the surface
// (tAbove = tInside = that sample): its bracket would lie past the stop.
void linearSearch(vec2 entry, vec2 stepUV, int steps, out float tAbove, out float tInside) {
    tAbove = 0.0;
    tInside = 1.0;
    float n = float(steps);
    for (int i = 0; i <= steps; ++i) {
        float t = float(i) / n;
        if (i > 0 && float(i - 1) / n >= g_searchStop) {
            // A shadow ray: whatever the refinement finds lies past the stop (occludedBefore).
            tAbove = tInside = float(i - 1) / n;
            return;
        }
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

// The smallest root s ≥ 0 of c2 s² + c1 s + c0 with c0 > 0 (the ray starts above the patch), or
// −1 when there is none; c2 negligible against the other terms: the linear equation.
float firstRoot(float c0, float c1, float c2) {
    float root = -1.0;
    if (abs(c2) <= 1e-7 * max(abs(c1), abs(c0))) {
        if (c1 < 0.0) root = -c0 / c1;
    } else {
        float disc = c1 * c1 - 4.0 * c2 * c0;
        if (disc >= 0.0) {
            float q = -0.5 * (c1 + (c1 >= 0.0 ? sqrt(disc) : -sqrt(disc)));
            float r0 = q / c2, r1 = q != 0.0 ? c0 / q : r0;
            float lo = min(r0, r1), hi = max(r0, r1);
            root = lo >= 0.0 ? lo : hi;
        }
    }
    return root;
}

// The exact intersection in one cell (between four texel centres, read with one gather) of the
// ray through the point uv at depth z, moving duv and dz per unit t: true with the first hit
// dtHit ahead (in t), else false with dtExit where the ray leaves the cell (capped at dtMax).
// Mirrors HeightField::cellHit.
bool cellHit(vec2 uv, vec2 duv, float z, float dz, float dtMax, out float dtHit, out float dtExit) {
    vec2 size = vec2(textureSize(u_depth, 0));
    vec2 P = uv * size - 0.5, dP = duv * size;
    vec2 cell = vec2(dP.x < 0.0 ? ceil(P.x) - 1.0 : floor(P.x), dP.y < 0.0 ? ceil(P.y) - 1.0 : floor(P.y));
    vec2 ends = mix(cell, cell + 1.0, greaterThan(dP, vec2(0.0)));
    float ex = dP.x != 0.0 ? (ends.x - P.x) / dP.x : 1e30, ey = dP.y != 0.0 ? (ends.y - P.y) / dP.y : 1e30;
    dtExit = max(0.0, min(min(ex, ey), dtMax));
    // x: (i, j+1), y: (i+1, j+1), z: (i+1, j), w: (i, j): the cell's corners.
    vec4 g = textureGather(u_depth, (cell + 1.0) / size, 0);
    ++g_fetches;
    float A = g.w, B = g.z - g.w, C = g.x - g.w, D = g.w - g.z - g.x + g.y;
    vec2 a = P - cell;
    float c0 = A + B * a.x + C * a.y + D * a.x * a.y - z;
    float c1 = B * dP.x + C * dP.y + D * (a.x * dP.y + dP.x * a.y) - dz;
    float c2 = D * dP.x * dP.y;
    dtHit = 0.0;
    if (c0 <= 0.0) return true;
    float root = firstRoot(c0, c1, c2);
    if (root >= 0.0 && root <= dtExit) {
        dtHit = root;
        return true;
    }
    return false;
}

// Cone stepping (ALGORITHMS.md §4). u_cone holds (depth, cone ratio) per texel, read with
// texelFetch: a ray point over texel k, δ plane widths from the apex's axis, advances by
// s = (c (d_k − t) − δ) / (ρ + c) and stays in the cone. Where s would be shorter than 1/8 texel
// of travel (1/1024 of the depth for steep rays), the exact test of the cell under the ray
// takes over, up to where the ray leaves the cell. Returns the bracket to refine; an exact hit
// returns tAbove = tInside. Relaxed cones (CONE_RELAXED) may enter the solid once, so their
// steps test the surface; conservative ones never do. When the steps run out above the surface,
// `fallback` linear steps carry on to the end of the volume. Mirrors ReliefSearch::coneSteps.
#define CONE_RELAXED (METHOD == METHOD_CONE || METHOD == METHOD_CONE_SECANT)
const int CONE_EXACT_CELLS = 16;  // ReliefSearch.hpp's coneExactCells
void coneSteps(vec2 entry, vec2 stepUV, int fallback, out float tAbove, out float tInside) {
    float rho = length(vec2(stepUV.x, stepUV.y * u_aspect));
    ivec2 size = textureSize(u_cone, 0);
    vec2 fsize = vec2(size);
    float minStep = min(rho > 0.0 ? 0.125 / (fsize.x * rho) : 1e30, 1.0 / 1024.0);
    float invW = 1.0 / fsize.x;
    vec2 invSize = 1.0 / fsize;
    float t = 0.0;
    tAbove = 0.0;
    tInside = 1.0;
    // Up to u_coneSteps cone steps and CONE_EXACT_CELLS exact cell tests. Two nested loops:
    // runs of cone steps, each ended by one cell test. Fragments are shaded in groups that run a
    // loop until all of them leave it, so keeping the rare cell test out of the cone steps' loop
    // saves doing both each time.
    int cones = u_coneSteps, cells = CONE_EXACT_CELLS;
    while (true) {
        bool stalled = false;
        vec2 uv;
        float z;
        while (true) {
            uv = rayUV(entry, stepUV, t);
            z = t - (t * t) * g_rayBend;
            // In texels (square in plane widths: a texel is 1/W both ways).
            vec2 P = uv * fsize;
            vec2 kc = u_tiling ? floor(P) : clamp(floor(P), vec2(0.0), fsize - 1.0);
            float delta = length(P - kc - 0.5) * invW;
            if (u_tiling) kc -= fsize * floor((kc + 0.5) * invSize);  // +0.5: never rounds to the size
            vec2 dc = texelFetch(u_cone, ivec2(kc), 0).rg;
            ++g_fetches;
            float s = rho + dc.y > 0.0 ? (dc.y * (dc.x - z) - delta) / (rho + dc.y) : -1.0;
            if (s < minStep) {
                stalled = true;
                break;
            }
            if (cones == 0) break;
            --cones;
            float next = min(t + s, 1.0);
            if ((CONE_RELAXED || next >= 1.0) && gapAt(entry, stepUV, next) <= 0.0) {
                tAbove = t;
                tInside = next;
                return;
            }
            t = next;
        }
        if (!stalled || cells == 0) break;
        --cells;
        // The ray's local direction (the curved ray's tangent; the straight ray itself on planes).
        vec2 duv = stepUV + (2.0 * t) * g_rayCurveUV;
        float dz = 1.0 - (2.0 * t) * g_rayBend;
        float dtHit, dtExit;
        if (cellHit(uv, duv, z, dz, 1.0 - t, dtHit, dtExit)) {
            tAbove = tInside = t + dtHit;
            return;
        }
        t += dtExit;
        if (t >= 1.0) break;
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

#if METHOD == METHOD_MAXMIP
float maxmipTrace(vec2 entry, vec2 stepUV);  // maxmip.glsl, appended after this file
#endif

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
    if (tb <= 0.0 || ta == tb) return tb;  // an exact hit (or the top)
#if METHOD == METHOD_CONE_SECANT
    return secantRefine(entry, stepUV, ta, tb);
#else
    return binaryRefine(entry, stepUV, ta, tb);
#endif
#elif METHOD == METHOD_MAXMIP
    return maxmipTrace(entry, stepUV);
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

#if CONE_METHOD
// The light-ray walks' exact cell test (§4.7, §4.8): does the ray through the point Pc (texel
// coordinates from texel centres) at depth z, moving dP texels and dz depth per unit t, meet the
// surface of the cell under it (four texel centres, one gather) within `cap`? dtExit: where it
// leaves the cell (at most cap). cellHit's patch, but only a root's existence is asked: with
// f(0) = c0 > 0, f has a root in [0, M] when f(M) <= 0, or when f is convex with its minimum
// inside (0, M) and the minimum reaches zero; no square root, no division. forward: the sides
// the ray moves toward (dP >= 0); invdP: 1/dP, 1e30 where dP is 0.
bool cellMet(vec2 Pc, vec2 dP, vec2 invdP, bvec2 forward, vec2 invSize, float z, float dz, float cap, out float dtExit) {
    vec2 cell = mix(ceil(Pc) - 1.0, floor(Pc), forward);
    vec2 ends = mix(cell, cell + 1.0, forward);
    vec2 e = (ends - Pc) * invdP;
    dtExit = max(0.0, min(min(e.x, e.y), cap));
    // x: (i, j+1), y: (i+1, j+1), z: (i+1, j), w: (i, j): the cell's corners.
    vec4 g = textureGather(u_depth, (cell + 1.0) * invSize, 0);
    ++g_fetches;
    float A = g.w, B = g.z - g.w, C = g.x - g.w, D = g.w - g.z - g.x + g.y;
    vec2 a = Pc - cell;
    float c0 = A + B * a.x + C * a.y + D * a.x * a.y - z;
    if (c0 <= 0.0) return true;  // inside already
    float c1 = B * dP.x + C * dP.y + D * (a.x * dP.y + dP.x * a.y) - dz;
    float c2 = D * dP.x * dP.y;
    float M = dtExit;
    return c0 + M * (c1 + c2 * M) <= 0.0 || (c2 > 0.0 && c1 < 0.0 && -c1 < 2.0 * c2 * M && c1 * c1 >= 4.0 * c2 * c0);
}
#endif

#if METHOD == METHOD_CONE_CONSERVATIVE
// Conservative cones answer a shadow ray from the shaded end (ALGORITHMS.md §4.7): the light ray
// walked up from the stop toward the light. A conservative cone holds no surface point, so a ray
// point inside the cone of the texel under it is above the surface, and so is the ray up to where
// it leaves that cone: s = (c (d_k − t) − δ) / (ρ − c) further up, or all the way when ρ ≤ c (the
// cone widens faster than the ray moves away from its axis). Outside a non-tiling map the surface
// is the clamped edge: the ray point is projected onto the map's texel-centre rectangle, where the
// depth is the same, and an axis along which the ray has left the map for good no longer moves the
// projection.
// Every pass makes both tests at the ray point: the cone lookup and the exact test of the cell
// under it (the view ray's cellHit, run upward, answering only whether a root lies in the cell).
// The ray is clear up to the cell's edge and up to where it leaves the cone, so it moves by the
// longer of the two. (A CPU driver runs both sides of a branch under masks, so a pass that chose
// one test paid for both: 10-13% of the frame at 128 lights on llvmpipe.)
// Exact within 4 u_coneSteps + CONE_EXACT_CELLS passes; in the `linearStepsFor` passes after them
// (the safety net: 0.2% of the demo wall's light rays at 128 lights) a pass moves at least an equal
// share of the rest of the way up, so the last one reaches the top: samples with exact cell tests.
bool occludedUpward(vec2 entry, vec2 stepUV, float stop) {
    if (stop <= 0.0) return false;  // nothing of the ray lies before the stop
    vec2 fsize = vec2(textureSize(u_cone, 0));
    vec2 invSize = 1.0 / fsize;
    float invW = invSize.x;
    vec2 lo = 0.5 * invSize, hi = 1.0 - 0.5 * invSize;
    // Per ray: the upward direction in texels per unit t, its inverse, the cell-choice sides.
    vec2 dP = -stepUV * fsize;
    vec2 invdP = vec2(dP.x != 0.0 ? 1.0 / dP.x : 1e30, dP.y != 0.0 ? 1.0 / dP.y : 1e30);
    bvec2 forward = greaterThanEqual(dP, vec2(0.0));  // not moving along an axis: either cell will do
    float rho0 = length(vec2(stepUV.x, stepUV.y * u_aspect));
    vec2 up = -stepUV, edge = mix(lo, hi, greaterThan(up, vec2(0.0)));  // the edges it moves toward
    float t = stop;
    int net = linearStepsFor(stepUV);
    for (int pass = 4 * u_coneSteps + CONE_EXACT_CELLS + net; pass > 0; --pass) {
        vec2 uv = entry + t * stepUV;
        // Tiling and clamped both computed, one chosen (branch-free: see above).
        vec2 Pt = floor(uv * fsize);
        Pt -= fsize * floor((Pt + 0.5) * invSize);  // a whole texel index, wrapped (+0.5: no rounding to the size)
        Pt += fract(uv * fsize);
        // Past the edge the ray is moving away from (it cannot come back: the ray is straight).
        bvec2 away = greaterThan((uv - edge) * up, vec2(0.0));
        vec2 dir = mix(up, vec2(0.0), away);
        vec2 P = u_tiling ? Pt : clamp(uv, lo, hi) * fsize;
        float rho = u_tiling || !any(away) ? rho0 : length(vec2(dir.x, dir.y * u_aspect));
        vec2 kc = min(floor(P), fsize - 1.0);
        float delta = length(P - kc - 0.5) * invW;
        vec2 dc = texelFetch(u_cone, ivec2(kc), 0).rg;
        ++g_fetches;
        float room = dc.y * (dc.x - t) - delta;
        if (room > 0.0 && rho <= dc.y) return false;  // the rest of the way up lies in this cone
        // The exact test of the cell under the ray, going up (dz = -1), up to the top.
        float dtExit;
        if (cellMet(uv * fsize - 0.5, dP, invdP, forward, invSize, t, -1.0, t, dtExit)) return true;
        // Free up to the cell's edge, and up to where the ray leaves the cone: the longer of the two.
        float advance = max(dtExit, room > 0.0 ? room / (rho - dc.y) : 0.0);
        t -= pass > net ? advance : max(advance, t / float(pass));
        if (t <= 0.0) return false;
    }
    return false;
}
#endif

#if CONE_RELAXED
// Relaxed cones answer a shadow ray going down from where it enters the volume to the stop
// (ALGORITHMS.md §4.8), in the upward walk's shape: every pass makes the cone lookup and the exact
// test of the cell under the ray point, and moves by the longer of the cell's remaining length and
// the cone step s = (c (d_k − t) − δ) / (ρ + c) (coneSteps' step), never past the stop. A relaxed
// cone lets the ray enter the solid at most once within a step, so a point found above the surface
// proves the step before it clear; a point found inside (the cell test's c0 <= 0) proves a hit
// before it. The cell test asks only whether a root lies in the cell before the stop. Off a
// non-tiling map the cone step starts from the point's projection onto the map (as the upward
// walk's does), never past where the ray comes back in over an edge. Exact within
// 4 u_coneSteps + CONE_EXACT_CELLS passes; then the `linearStepsFor` passes of the safety net
// (each at least an equal share of the rest of the way to the stop) and a last check at the stop.
bool occludedDownward(vec2 entry, vec2 stepUV, float stop) {
    if (stop <= 0.0) return false;  // nothing of the ray lies before the stop
    vec2 fsize = vec2(textureSize(u_cone, 0));
    vec2 invSize = 1.0 / fsize;
    float invW = invSize.x;
    // Per ray: the direction in texels per unit t, its inverse, the cell-choice sides, the slope.
    vec2 dP = stepUV * fsize;
    vec2 invdP = vec2(dP.x != 0.0 ? 1.0 / dP.x : 1e30, dP.y != 0.0 ? 1.0 / dP.y : 1e30);
    bvec2 forward = greaterThanEqual(dP, vec2(0.0));  // not moving along an axis: either cell will do
    float rho = length(vec2(stepUV.x, stepUV.y * u_aspect));
    vec2 lo = 0.5 * invSize, hi = 1.0 - 0.5 * invSize;
    vec2 invStep = vec2(stepUV.x != 0.0 ? 1.0 / stepUV.x : 1e30, stepUV.y != 0.0 ? 1.0 / stepUV.y : 1e30);
    float t = 0.0;
    int net = linearStepsFor(stepUV);
    for (int pass = 4 * u_coneSteps + CONE_EXACT_CELLS + net; pass >= 0; --pass) {
        vec2 uv = entry + t * stepUV;
        vec2 P = uv * fsize;
        // The point the cone step starts from, over a texel's square (the relaxed cone holds for
        // rays from there, §4.3), and its slope. Tiling: the point itself, its texel wrapped.
        // Clamped: the point's projection onto the texel-centre rectangle, where the depth is the
        // same; the projection does not move along an axis the ray is outside on, until the ray
        // comes back in (at tIn further down), so a step from it is a straight ray only up to there.
        vec2 Pt = floor(P);
        Pt -= fsize * floor((Pt + 0.5) * invSize);  // a whole texel index, wrapped (+0.5: no rounding to the size)
        Pt += fract(P);
        bvec2 below = lessThan(uv, lo), beyond = greaterThan(uv, hi);
        bvec2 off = bvec2(below.x || beyond.x, below.y || beyond.y);
        vec2 back = (mix(hi, lo, below) - uv) * invStep;  // when an axis the ray is off on comes back in
        vec2 tIn2 = mix(vec2(1e30), mix(vec2(1e30), back, greaterThan(back, vec2(0.0))), off);
        vec2 dir = mix(stepUV, vec2(0.0), off);
        vec2 Q = u_tiling ? Pt : clamp(uv, lo, hi) * fsize;
        float rhoQ = u_tiling || !any(off) ? rho : length(vec2(dir.x, dir.y * u_aspect));
        float tIn = u_tiling ? 1e30 : min(tIn2.x, tIn2.y);
        vec2 kc = min(floor(Q), fsize - 1.0);
        float delta = length(Q - kc - 0.5) * invW;
        vec2 dc = texelFetch(u_cone, ivec2(kc), 0).rg;
        ++g_fetches;
        // The exact test of the cell under the point, going down (dz = 1), up to the stop.
        float dtExit;
        if (cellMet(P - 0.5, dP, invdP, forward, invSize, t, 1.0, stop - t, dtExit)) return true;
        if (t >= stop) return false;  // above the surface at the stop
        float cone = rhoQ + dc.y > 0.0 ? min((dc.y * (dc.x - t) - delta) / (rhoQ + dc.y), tIn) : 0.0;
        float advance = max(dtExit, cone);
        t = min(t + (pass > net ? advance : max(advance, (stop - t) / float(max(pass, 1)))), stop);
    }
    return false;
}
#endif

// A shadow ray's question (ALGORITHMS.md §3.8): is the surface met along this ray before `stop`?
// The cone methods answer with their light-ray walks (exact up to their budgets; they decide only
// the answer, never the hit). The others answer as `searchRay(entry, stepUV) < stop` would,
// without the work that cannot change it: the searches end at the stop, and a bracket
// [tAbove, tInside] that lies wholly before or after it is not refined (the refined hit lies
// inside the bracket).
bool occludedBefore(vec2 entry, vec2 stepUV, float stop) {
#if METHOD == METHOD_CONE_CONSERVATIVE
    return occludedUpward(entry, stepUV, stop);
#elif CONE_RELAXED
    return occludedDownward(entry, stepUV, stop);
#else
    vec2 dx = dFdx(entry), dy = dFdy(entry);  // as in searchRay
    if (!g_footprintSet) setFootprintFrom(dx, dy);
#if METHOD == METHOD_MAXMIP
    return maxmipTrace(entry, stepUV) < stop;
#elif METHOD == METHOD_BINARY
    return binaryRefine(entry, stepUV, 0.0, 1.0) < stop;
#else
    int steps = linearStepsFor(stepUV);
    float ta, tb;
    g_searchStop = stop;
    linearSearch(entry, stepUV, steps, ta, tb);
    g_searchStop = 2.0;
    if (tb < stop) return true;  // an exact hit, or a bracket before the stop
    if (ta >= stop || ta == tb) return false;
#if METHOD == METHOD_LINEAR
    return false;  // its hit is tInside, at or past the stop
#elif METHOD == METHOD_INTERVAL
    return secantRefine(entry, stepUV, ta, tb) < stop;
#else
    return binaryRefine(entry, stepUV, ta, tb) < stop;
#endif
#endif
#endif
}
