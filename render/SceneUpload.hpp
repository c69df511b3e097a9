#pragma once
// Hands scene products (core/scene) to a renderer. The studio's viewport and relievo-cli use
// the same calls, so a frame sees the same data in both.
#include "core/scene/Scene.hpp"
#include "render/Renderer.hpp"

namespace relievo::render {

// Lights, SH9 and the background probe of `environment`; null clears all three. The renderer
// then uses what the frame's lighting mode and background setting ask for.
inline void uploadEnvironment(Renderer& renderer, const scene::Environment* environment) {
    renderer.setLightSet(environment && environment->lights ? *environment->lights : LightSet{});
    renderer.setSH9(environment ? environment->sh : SH9{});
    renderer.setEnvironmentImage(environment && environment->probe ? *environment->probe : Image{});
}

}  // namespace relievo::render
