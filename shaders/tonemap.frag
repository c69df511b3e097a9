// HDR radiance -> display: exposure, tone curve, sRGB encoding, and the background (flat colour
// or the probe) where the relief does not cover the pixel.
in vec2 v_texcoord;
out vec4 o_color;

layout(binding = HDR_UNIT) uniform sampler2D u_hdr;
// Lat-long probe (ALGORITHMS.md §1), uploaded bottom row first, with mipmaps; sampled with
// wrap in s (φ runs round) and clamp in t (the poles).
layout(binding = ENVIRONMENT_UNIT) uniform sampler2D u_env;
// A progressive frame's light-set sum shown before every light is in: total power / power
// drawn (1 otherwise, and exactly 1 once complete).
layout(location = RADIANCE_SCALE_LOCATION) uniform float u_radianceScale;

// The probe seen along the ray through `ndc`.
vec3 environment(vec2 ndc) {
    vec4 a = u_invViewProj * vec4(ndc, -1.0, 1.0), b = u_invViewProj * vec4(ndc, 1.0, 1.0);
    vec3 d = normalize(u_worldToProbe * normalize(b.xyz / b.w - a.xyz / a.w));
    float theta = acos(clamp(d.z, -1.0, 1.0));
    float phi = atan(d.y, -d.x);  // direction (−sinθ cosφ, sinθ sinφ, cosθ)
    vec2 uv = vec2(phi / (2.0 * PI) + 0.5, 1.0 - theta / PI);
    // u jumps by 1 where φ wraps (±180°): screen derivatives taken across that column would pick
    // the coarsest mip level. The true change of u is the jump's remainder, well under 1/2.
    vec2 dx = dFdx(uv), dy = dFdy(uv);
    dx.x -= round(dx.x);
    dy.x -= round(dy.x);
    return textureGrad(u_env, uv, dx, dy).rgb;
}

void main() {
    vec2 p = (gl_FragCoord.xy - u_offset) / u_size;
    vec4 hdr = texture(u_hdr, p);
    vec3 c = vec3(0.0);
    if (hdr.a > 0.0) c = toneCurve(hdr.rgb / hdr.a * (u_exposureScale * u_radianceScale), u_toneMap);  // coverage < 1 only where an upscaled edge blends
    vec3 background = u_background;
    if (u_envBackground) background = clamp(toneCurve(environment(p * 2.0 - 1.0) * u_exposureScale, u_toneMap), 0.0, 1.0);
    o_color = vec4(srgbEncode(mix(background, clamp(c, 0.0, 1.0), clamp(hdr.a, 0.0, 1.0))), 1.0);
}
