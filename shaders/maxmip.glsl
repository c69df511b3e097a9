// Method maxmip (ALGORITHMS.md §3.11): the exact first hit of the straight ray on the bilinear
// surface, found by descending the minimum-depth pyramid. Mirrors traceMaxMip (core/relief/
// MaxMip.cpp) step for step, in float. The ray is the straight one of the entry's tangent frame:
// the curved-ray terms g_rayCurveUV and g_rayBend are not applied. At most MAXMIP_MAX_ITERATIONS
// node visits; a ray that needs more stops where it is (above the surface).
// Needs u_depth and g_fetches (relief_search.glsl) before it.
layout(binding = MAXMIP_UNIT) uniform sampler2D u_maxmip;  // level L = pyramid level L, texelFetch only

const float MAXMIP_FAR = 1e30;  // a bound beyond every ray (the clamped outside of the map)

// One axis: cell coordinate X = u·W − 0.5 along X0 + t·dX, n cells (= texels).
struct MaxMipAxis {
    float X0;
    float dX;
    int n;
};

float maxmipLo(MaxMipAxis A, int level, int a) { return !u_tiling && a == 0 ? -MAXMIP_FAR : float(a << level); }

float maxmipHi(MaxMipAxis A, int level, int a) {
    int e = (a + 1) << level;
    if (e >= A.n) return u_tiling ? float(A.n) : MAXMIP_FAR;
    return float(e);
}

float maxmipCrossing(MaxMipAxis A, float bound) { return (bound - A.X0) / A.dX; }

float maxmipExit(MaxMipAxis A, int level, int a) {
    if (A.dX > 0.0) {
        float h = maxmipHi(A, level, a);
        return h >= MAXMIP_FAR ? MAXMIP_FAR : maxmipCrossing(A, h);
    }
    if (A.dX < 0.0) {
        float l = maxmipLo(A, level, a);
        return l <= -MAXMIP_FAR ? MAXMIP_FAR : maxmipCrossing(A, l);
    }
    return MAXMIP_FAR;
}

// The child of node a (level > 0) that holds the ray at depth t; the crossing parameter is the
// one the exit test computes, so a ray on a boundary always goes on.
int maxmipChild(MaxMipAxis A, int level, int a, float t) {
    int right = 2 * a + 1;
    if ((right << (level - 1)) >= A.n) return 2 * a;
    float mid = float(right << (level - 1));
    if (A.dX > 0.0) return t >= maxmipCrossing(A, mid) ? right : 2 * a;
    if (A.dX < 0.0) return t < maxmipCrossing(A, mid) ? right : 2 * a;
    return A.X0 >= mid ? right : 2 * a;
}

void maxmipStep(inout MaxMipAxis A, int level, inout int a) {
    a += A.dX > 0.0 ? 1 : -1;
    if (!u_tiling) return;  // border nodes reach to infinity: never stepped past
    if ((a << level) >= A.n) {
        a = 0;
        A.X0 -= float(A.n);
    } else if (a < 0) {
        a = (A.n - 1) >> level;
        A.X0 += float(A.n);
    }
}

float maxmipTexel(ivec2 size, int i, int k) {
    if (u_tiling) {
        i = i >= size.x ? i - size.x : i;
        k = k >= size.y ? k - size.y : k;
    } else {
        i = clamp(i, 0, size.x - 1);
        k = clamp(k, 0, size.y - 1);
    }
    ++g_fetches;
    return texelFetch(u_depth, ivec2(i, k), 0).r;
}

// Smallest root of c2 t² + c1 t + c0 in [lo, hi], or -1.
float maxmipRoot(float c2, float c1, float c0, float lo, float hi) {
    float r0 = -1.0, r1 = -1.0;
    float scale = max(max(abs(c2), abs(c1)), max(abs(c0), 1e-30));
    if (abs(c2) <= 1e-7 * scale) {
        if (c1 != 0.0) r0 = -c0 / c1;
    } else {
        float disc = c1 * c1 - 4.0 * c2 * c0;
        if (disc < 0.0) {
            if (disc > -1e-6 * c1 * c1) disc = 0.0;
            else return -1.0;
        }
        float sq = sqrt(disc);
        float q = -0.5 * (c1 + (c1 >= 0.0 ? sq : -sq));
        r0 = q / c2;
        r1 = q != 0.0 ? c0 / q : -c1 / (2.0 * c2);
    }
    const float eps = 1e-6;
    float best = -1.0;
    if (r0 >= lo - eps && r0 <= hi + eps) best = clamp(r0, lo, hi);
    if (r1 >= lo - eps && r1 <= hi + eps && (best < 0.0 || r1 < best)) best = clamp(r1, lo, hi);
    return best;
}

float maxmipTrace(vec2 entry, vec2 stepUV) {
    ivec2 size = textureSize(u_depth, 0);
    MaxMipAxis ax = MaxMipAxis(entry.x * float(size.x) - 0.5, stepUV.x * float(size.x), size.x);
    MaxMipAxis ay = MaxMipAxis(entry.y * float(size.y) - 0.5, stepUV.y * float(size.y), size.y);
    if (u_tiling) {
        ax.X0 -= float(size.x) * floor(ax.X0 / float(size.x));
        ay.X0 -= float(size.y) * floor(ay.X0 / float(size.y));
    }
    int top = textureQueryLevels(u_maxmip) - 1;
    int L = top, a = 0, b = 0;
    float t = 0.0;
    for (int it = 0; it < MAXMIP_MAX_ITERATIONS; ++it) {
        float tx = maxmipExit(ax, L, a), ty = maxmipExit(ay, L, b);
        float tExit = min(min(tx, ty), 1.0);
        float m = texelFetch(u_maxmip, ivec2(a, b), L).r;
        ++g_fetches;
        if (m < tExit) {
            t = max(t, m);
            if (L > 0) {
                a = maxmipChild(ax, L, a, t);
                b = maxmipChild(ay, L, b, t);
                --L;
                continue;
            }
            // One cell (with the clamped outside beyond a border cell): each bilinear patch the
            // ray crosses in [t, tExit], solved exactly.
            float cx = tExit, cy = tExit;
            if (!u_tiling && a == 0 && ax.dX != 0.0) {
                float c = maxmipCrossing(ax, 0.0);
                if (c > t && c < tExit) cx = c;
            }
            if (!u_tiling && b == 0 && ay.dX != 0.0) {
                float c = maxmipCrossing(ay, 0.0);
                if (c > t && c < tExit) cy = c;
            }
            float cuts[4] = float[4](t, min(cx, cy), max(cx, cy), tExit);
            for (int s = 0; s < 3; ++s) {
                float s0 = cuts[s], s1 = cuts[s + 1];
                if (s > 0 && s1 <= s0) continue;
                float mid = 0.5 * (s0 + s1);
                int ix = !u_tiling && a == 0 && ax.X0 + mid * ax.dX < 0.0 ? -1 : a;
                int iy = !u_tiling && b == 0 && ay.X0 + mid * ay.dX < 0.0 ? -1 : b;
                float t00 = maxmipTexel(size, ix, iy), t10 = maxmipTexel(size, ix + 1, iy);
                float t01 = maxmipTexel(size, ix, iy + 1), t11 = maxmipTexel(size, ix + 1, iy + 1);
                float A = t00, B = t10 - t00, C = t01 - t00, D = t00 - t10 - t01 + t11;
                float px = ax.X0 - float(ix), py = ay.X0 - float(iy);
                float c0 = A + B * px + C * py + D * px * py;
                float c1 = B * ax.dX + C * ay.dX + D * (px * ay.dX + ax.dX * py) - 1.0;
                float c2 = D * ax.dX * ay.dX;
                if (c0 + s0 * (c1 + s0 * c2) <= 0.0) return s0;
                float r = maxmipRoot(c2, c1, c0, s0, s1);
                if (r >= 0.0) return r;
                if (s1 >= tExit) break;
            }
        }
        // The ray leaves the node above its surface: on to the neighbour, one level up.
        if (tExit >= 1.0) return 1.0;
        t = tExit;
        bool stepX = tx <= ty, stepY = ty <= tx;
        if (stepX) maxmipStep(ax, L, a);
        if (stepY) maxmipStep(ay, L, b);
        if (L < top) {
            ++L;
            a >>= 1;
            b >>= 1;
        }
    }
    return t;
}
