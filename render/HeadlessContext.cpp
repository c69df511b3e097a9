#include "render/HeadlessContext.hpp"

#include "core/Error.hpp"

#include <GL/osmesa.h>

#include <cstdlib>
#include <vector>

namespace relievo::render {

struct HeadlessContext::Impl {
    OSMesaContext ctx = nullptr;
    std::vector<unsigned char> buffer = std::vector<unsigned char>(16 * 16 * 4);
};

namespace {
void* osmesaProc(const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); }
}  // namespace

HeadlessContext::HeadlessContext() : d(std::make_unique<Impl>()) {
    ::setenv("GALLIUM_DRIVER", "llvmpipe", 0);
    const int attribs[] = {OSMESA_FORMAT,          OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,    OSMESA_CONTEXT_MAJOR_VERSION,  4,  OSMESA_CONTEXT_MINOR_VERSION,
                           5,                      0};
    d->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!d->ctx) throw Error("could not create an OSMesa OpenGL 4.5 core context (is GALLIUM_DRIVER=llvmpipe?)");
    // The window-system buffer is unused (the renderer draws into its own framebuffers).
    if (!OSMesaMakeCurrent(d->ctx, d->buffer.data(), GL_UNSIGNED_BYTE, 16, 16)) {
        OSMesaDestroyContext(d->ctx);
        throw Error("could not make the OSMesa context current");
    }
}

HeadlessContext::~HeadlessContext() {
    if (d->ctx) OSMesaDestroyContext(d->ctx);
}

ProcLoader HeadlessContext::loader() { return &osmesaProc; }

void* HeadlessContext::currentContext() { return OSMesaGetCurrentContext(); }

}  // namespace relievo::render
