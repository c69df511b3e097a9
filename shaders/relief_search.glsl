// Searches along a ray through the relief volume: p(t) = entry + t * step at depth t in [0,1].
// Each function mirrors core/ReliefSearch.cpp step for step.
// Step counts and u_aspect come from the frame block (common.glsl).
layout(binding = DEPTH_UNIT) uniform sampler2D u_depth;
layout(binding = CONE_UNIT) uniform sampler2D u_cone;  // cone ratios (plane widths per unit depth), nearest filter

// Depth fetches made so far by this fragment (for the hit-steps heat map).
int g_fetches = 0;

float depthAt(vec2 uv) {
    ++g_fetches;
    return texture(u_depth, uv).r;
}

// f <= 0: the point is inside the solid.
float gapAt(vec2 entry, vec2 stepUV, float t) { return depthAt(entry + t * stepUV) - t; }

// Samples t = i/N, i = 0..N; the first inside is tInside, the sample before it tAbove.
void linearSearch(vec2 entry, vec2 stepUV, out float tAbove, out float tInside) {
    tAbove = 0.0;
    tInside = 1.0;
    float n = float(u_linearSteps);
    for (int i = 0; i <= u_linearSteps; ++i) {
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
// cone steps end above the surface, linear steps carry on to the end of the volume.
void coneSteps(vec2 entry, vec2 stepUV, out float tAbove, out float tInside) {
    float rho = length(vec2(stepUV.x, stepUV.y * u_aspect));
    float t = 0.0, prev = 0.0;
    bool inside = false;
    for (int i = 0; i < u_coneSteps; ++i) {
        float h = gapAt(entry, stepUV, t);
        if (h <= 0.0) { inside = true; break; }
        float c = texture(u_cone, entry + t * stepUV).r;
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
    float dt = (1.0 - t) / float(u_linearSteps);
    tAbove = t;
    tInside = 1.0;
    for (int i = 1; i <= u_linearSteps; ++i) {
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
#if METHOD == METHOD_CONE || METHOD == METHOD_CONE_CONSERVATIVE || METHOD == METHOD_CONE_SECANT
    float ta, tb;
    coneSteps(entry, stepUV, ta, tb);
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
    linearSearch(entry, stepUV, ta, tb);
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
