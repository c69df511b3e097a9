#include "render/ShaderInterface.hpp"

#include "core/Error.hpp"
#include "core/project/RenderSettings.hpp"
#include "core/relief/MaxMip.hpp"
#include "render/ShaderLibrary.hpp"

#include <cstddef>
#include <iterator>
#include <utility>

namespace relievo::render {

namespace {

std::string define(const std::string& name, long value) { return "#define " + name + " " + std::to_string(value) + "\n"; }

// Every program's defines: the methods, display, lighting and tone-map modes by name (their
// values from the C++ enums), and the bindings of ShaderInterface.hpp.
std::string sharedDefines() {
    std::string s;
    const char* methods[] = {"TEXTURE", "NORMAL",   "PARALLAX", "PARALLAX_LIMITED", "PARALLAX_SLOPE",
                             "PARALLAX_ITERATIVE", "LINEAR", "BINARY", "RELIEF", "INTERVAL",
                             "CONE",    "CONE_SECANT", "CONE_CONSERVATIVE", "MAXMIP"};
    static_assert(std::size(methods) == allMethods.size());
    for (std::size_t i = 0; i < std::size(methods); ++i) s += define("METHOD_" + std::string(methods[i]), long(allMethods[i]));
    const std::pair<DisplayMode, const char*> displays[] = {{DisplayMode::Shaded, "SHADED"},
                                                            {DisplayMode::Albedo, "ALBEDO"},
                                                            {DisplayMode::Normals, "NORMALS"},
                                                            {DisplayMode::Depth, "DEPTH"},
                                                            {DisplayMode::HitSteps, "HIT_STEPS"},
                                                            {DisplayMode::Wireframe, "WIREFRAME"},
                                                            {DisplayMode::TangentFrame, "TANGENT_FRAME"},
                                                            {DisplayMode::HoleMask, "HOLE_MASK"}};
    for (const auto& [mode, name] : displays) s += define("DISPLAY_" + std::string(name), long(mode));
    const std::pair<LightingMode, const char*> lightings[] = {
        {LightingMode::PointLight, "POINT"}, {LightingMode::LightSet, "LIGHT_SET"}, {LightingMode::SH9, "SH9"}};
    for (const auto& [mode, name] : lightings) s += define("LIGHTING_" + std::string(name), long(mode));
    const std::pair<ToneMap, const char*> toneMaps[] = {
        {ToneMap::Clamp, "CLAMP"}, {ToneMap::Reinhard, "REINHARD"}, {ToneMap::Aces, "ACES"}};
    for (const auto& [curve, name] : toneMaps) s += define("TONE_MAP_" + std::string(name), long(curve));
    s += define("DEPTH_UNIT", DepthUnit) + define("NORMAL_UNIT", NormalUnit) + define("COLOR_UNIT", ColorUnit) +
         define("CONE_UNIT", ConeUnit) + define("HDR_UNIT", HdrUnit) + define("ENVIRONMENT_UNIT", EnvironmentUnit) +
         define("FRAME_BLOCK_BINDING", frameBlockBinding) + define("LIGHTS_BINDING", lightsBinding) +
         define("HITS_PASS_LOCATION", hitsPassLocation) +
         define("MASK_UNIT", MaskUnit) + define("MESH_POSITIONS_BINDING", meshPositionsBinding) +
         define("MESH_INDICES_BINDING", meshIndicesBinding) +
         define("HORIZON_UNIT", HorizonUnit) + define("MAXMIP_UNIT", MaxMipUnit) + define("MAXMIP_MAX_ITERATIONS", maxMipIterations);
    return s;
}

}  // namespace

std::string programHeader(Method m) {
    return "#version 450 core\n" + sharedDefines() + define("METHOD", long(m)) +
           define("METHOD_SEARCHES", methodSearches(m) ? 1 : 0) + shaderSource("common.glsl");
}

namespace {

struct BlockMember {
    const char* name;
    std::size_t offset;
};
#define RELIEVO_MEMBER(glsl, field) BlockMember{glsl, offsetof(FrameBlock, field)}
const BlockMember frameBlockMembers[] = {
    RELIEVO_MEMBER("u_viewProj", viewProj),         RELIEVO_MEMBER("u_invViewProj", invViewProj),
    RELIEVO_MEMBER("u_worldToProbe", worldToProbe), RELIEVO_MEMBER("u_sh[0]", sh),
    RELIEVO_MEMBER("u_eye", eye),                   RELIEVO_MEMBER("u_aspect", aspect),
    RELIEVO_MEMBER("u_light", light),               RELIEVO_MEMBER("u_lightColor", lightColor),
    RELIEVO_MEMBER("u_depthScale", depthScale),     RELIEVO_MEMBER("u_background", background),
    RELIEVO_MEMBER("u_shadowEpsilon", shadowEpsilon), RELIEVO_MEMBER("u_offset", offset),
    RELIEVO_MEMBER("u_size", size),                 RELIEVO_MEMBER("u_ambient", ambient),
    RELIEVO_MEMBER("u_specular", specular),         RELIEVO_MEMBER("u_shininess", shininess),
    RELIEVO_MEMBER("u_exposureScale", exposureScale), RELIEVO_MEMBER("u_linearSteps", linearSteps),
    RELIEVO_MEMBER("u_binarySteps", binarySteps),   RELIEVO_MEMBER("u_secantSteps", secantSteps),
    RELIEVO_MEMBER("u_iterations", iterations),     RELIEVO_MEMBER("u_coneSteps", coneSteps),
    RELIEVO_MEMBER("u_lightCount", lightCount),     RELIEVO_MEMBER("u_display", display),
    RELIEVO_MEMBER("u_lighting", lighting),         RELIEVO_MEMBER("u_toneMap", toneMap),
    RELIEVO_MEMBER("u_tiling", tiling),             RELIEVO_MEMBER("u_shadows", shadows),
    RELIEVO_MEMBER("u_hasColor", hasColor),         RELIEVO_MEMBER("u_envBackground", envBackground),
    RELIEVO_MEMBER("u_grazingLinearSteps", grazingLinearSteps), RELIEVO_MEMBER("u_filtering", filtering), RELIEVO_MEMBER("u_hasMask", hasMask),
    RELIEVO_MEMBER("u_horizonShadows", horizonShadows), RELIEVO_MEMBER("u_horizonSectors", horizonSectors),
};
#undef RELIEVO_MEMBER

}  // namespace

void checkFrameBlockLayout(const GladGLContext& gl, GLuint prog) {
    GLint size = 0;
    const GLuint block = gl.GetProgramResourceIndex(prog, GL_UNIFORM_BLOCK, "FrameParameters");
    const GLenum sizeProp = GL_BUFFER_DATA_SIZE;
    gl.GetProgramResourceiv(prog, GL_UNIFORM_BLOCK, block, 1, &sizeProp, 1, nullptr, &size);
    if (size <= 0 || std::size_t(size) > sizeof(FrameBlock))
        throw Error("renderer: the frame block has " + std::to_string(size) + " bytes, FrameBlock " +
                    std::to_string(sizeof(FrameBlock)));
    for (const BlockMember& m : frameBlockMembers) {
        const GLuint index = gl.GetProgramResourceIndex(prog, GL_UNIFORM, m.name);
        GLint offset = -1;
        const GLenum offsetProp = GL_OFFSET;
        if (index != GL_INVALID_INDEX) gl.GetProgramResourceiv(prog, GL_UNIFORM, index, 1, &offsetProp, 1, nullptr, &offset);
        if (offset != GLint(m.offset))
            throw Error(std::string("renderer: frame block member ") + m.name + " is at " + std::to_string(offset) +
                        ", FrameBlock puts it at " + std::to_string(m.offset));
    }
}

}  // namespace relievo::render
