#pragma once
// The renderer's view of the frame parameters (plain data, defined in core).
#include "core/project/RenderSettings.hpp"

namespace relievo::render {
using relievo::DisplayMode;
using relievo::Light;
using relievo::Material;
using relievo::OrbitCamera;
using relievo::RenderSettings;
using relievo::ToneMap;
}  // namespace relievo::render
