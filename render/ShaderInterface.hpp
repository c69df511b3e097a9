#pragma once
// What the C++ side and the GLSL side of the renderer agree on: texture units, buffer bindings,
// the modes' names (generated as defines beside the methods') and the std140 frame block.
#include "core/relief/Method.hpp"

#include <glad/gl.h>

#include <cstdint>
#include <string>

namespace relievo::render {

enum TextureUnit : GLuint { DepthUnit = 0, NormalUnit = 1, ColorUnit = 2, ConeUnit = 3, MaskUnit = 4, MaxMipUnit = 5, HorizonUnit = 6 };
enum DisplayUnit : GLuint { HdrUnit = 0, EnvironmentUnit = 1 };
inline constexpr GLuint frameBlockBinding = 0;  // uniform buffer
inline constexpr GLuint lightsBinding = 0;      // shader storage buffer
// The macro mesh's positions (float xyz) and indices, read by the hits pass and the wireframe to
// find the barycentrics of a fragment (MeshBuffers.hpp).
inline constexpr GLuint meshPositionsBinding = 1, meshIndicesBinding = 2;
inline constexpr GLint hitsPassLocation = 0;

// "#version", the defines (METHOD_*, METHOD, DISPLAY_*, LIGHTING_*, TONE_MAP_*, the bindings
// above) and common.glsl: what every stage of a program of method `m` starts with.
std::string programHeader(Method m);

// The std140 mirror of FrameParameters (common.glsl); checkFrameBlockLayout() holds
// the two together.
struct FrameBlock {
    float viewProj[16];
    float invViewProj[16];
    float worldToProbe[12];  // mat3: three columns, each padded to a vec4
    float sh[9][4];
    float eye[3];
    float aspect;
    float light[4];
    float lightColor[3];
    float depthScale;
    float background[3];
    float shadowEpsilon;
    float offset[2];
    float size[2];
    float ambient, specular, shininess, exposureScale;
    std::int32_t linearSteps, binarySteps, secantSteps, iterations;
    std::int32_t coneSteps, lightCount, display, lighting;
    std::int32_t toneMap, tiling, shadows, hasColor;
    std::int32_t envBackground, grazingLinearSteps, filtering, hasMask;
    std::int32_t horizonShadows, horizonSectors, horizonPad[2];  // horizon-map shadows (HORIZON_UNIT)
};
static_assert(sizeof(FrameBlock) == 496);

// Throws Error (a programming error) when the driver's layout of FrameParameters in `program`
// differs from FrameBlock's.
void checkFrameBlockLayout(const GladGLContext& gl, GLuint program);

}  // namespace relievo::render
