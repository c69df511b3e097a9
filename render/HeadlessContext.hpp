#pragma once
// An OSMesa OpenGL 4.5 core context for rendering without a display (CLI, tests).
#include "render/Renderer.hpp"

#include <memory>

namespace relievo::render {

class HeadlessContext {
public:
    // Creates and makes current a core-profile context. Selects llvmpipe unless
    // GALLIUM_DRIVER is already set (softpipe only offers GL 3.3). Throws Error on failure.
    HeadlessContext();
    ~HeadlessContext();
    HeadlessContext(const HeadlessContext&) = delete;
    HeadlessContext& operator=(const HeadlessContext&) = delete;

    static ProcLoader loader();
    // The OSMesa context current on this thread (for Renderer::initialize's context check).
    static void* currentContext();

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace relievo::render
