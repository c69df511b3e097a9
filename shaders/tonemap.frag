// HDR radiance -> display: exposure, tone curve, sRGB encoding, background where uncovered.
in vec2 v_texcoord;
out vec4 o_color;

uniform sampler2D u_hdr;
uniform float u_exposureScale;  // 2^EV
uniform int u_toneMap;          // 0 clamp, 1 Reinhard, 2 ACES (Narkowicz fit)
uniform vec3 u_background;
uniform vec2 u_offset;  // the target rectangle, in pixels
uniform vec2 u_size;
uniform bool u_envBackground;  // draw the probe where no relief is
uniform sampler2D u_env;       // lat-long probe (ALGORITHMS.md §1), uploaded bottom row first
uniform mat4 u_invViewProj;
uniform mat3 u_worldToProbe;

const float PI = 3.14159265358979;

vec3 environment(vec2 ndc) {
    vec4 a = u_invViewProj * vec4(ndc, -1.0, 1.0), b = u_invViewProj * vec4(ndc, 1.0, 1.0);
    vec3 d = normalize(u_worldToProbe * normalize(b.xyz / b.w - a.xyz / a.w));
    float theta = acos(clamp(d.z, -1.0, 1.0));
    float phi = atan(d.y, -d.x);  // direction (−sinθ cosφ, sinθ sinφ, cosθ)
    return texture(u_env, vec2(phi / (2.0 * PI) + 0.5, 1.0 - theta / PI)).rgb;
}

vec3 toSrgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    vec4 hdr = texture(u_hdr, (gl_FragCoord.xy - u_offset) / u_size);
    vec3 c = vec3(0.0);
    if (hdr.a > 0.0) {
        c = hdr.rgb / hdr.a * u_exposureScale;  // coverage < 1 only where an upscaled edge blends
        if (u_toneMap == 1) c = c / (1.0 + c);
        else if (u_toneMap == 2) c = clamp((c * (2.51 * c + 0.03)) / (c * (2.43 * c + 0.59) + 0.14), 0.0, 1.0);
    }
    vec3 background = u_background;
    if (u_envBackground) {
        vec3 e = environment(((gl_FragCoord.xy - u_offset) / u_size) * 2.0 - 1.0) * u_exposureScale;
        if (u_toneMap == 1) e = e / (1.0 + e);
        else if (u_toneMap == 2) e = clamp((e * (2.51 * e + 0.03)) / (e * (2.43 * e + 0.59) + 0.14), 0.0, 1.0);
        background = clamp(e, 0.0, 1.0);
    }
    o_color = vec4(toSrgb(mix(background, clamp(c, 0.0, 1.0), clamp(hdr.a, 0.0, 1.0))), 1.0);
}
