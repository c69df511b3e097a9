#pragma once
// A procedural brick wall (depth + colour), deterministic and tileable, so nothing has to be
// downloaded to see or test the renderer.
#include "core/image/Image.hpp"

namespace relievo {

struct DemoScene {
    Image depth;  // 1 channel, 0 = brick faces' top, deep mortar joints
    Image color;  // 3 channels, linear RGB
};

// `size` must be a multiple of 64 (the wall tiles then); the default is 384.
DemoScene makeDemoScene(int size = 384);

}  // namespace relievo
