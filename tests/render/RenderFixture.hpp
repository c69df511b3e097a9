#pragma once
// One OSMesa context and renderer per test process; frames with rays and hits read back.
#include "core/image/Image.hpp"
#include "core/image/NormalMap.hpp"
#include "render/HeadlessContext.hpp"
#include "render/Renderer.hpp"

#include <memory>

namespace relievo::testing {

struct Frame {
    Image radiance;  // RGBA linear
    Image rays;      // entry.u, entry.v, step.u, step.v
    Image hits;      // hit.u, hit.v, t, valid
};

class RenderFixture {
public:
    RenderFixture() : context_(std::make_unique<render::HeadlessContext>()) {
        renderer_.initialize(render::HeadlessContext::loader());
    }
    ~RenderFixture() { renderer_.release(); }

    render::Renderer& renderer() { return renderer_; }

    void setDepth(const Image& depth, double depthScale, bool tiling, const Image& color = {}, const Image& cone = {},
                  ConeKind kind = ConeKind::Relaxed) {
        renderer_.setScene({depth, computeNormals(depth, depthScale, tiling), color, cone, kind});
    }

    Frame render(const render::RenderSettings& s, int w, int h) {
        render::OffscreenTarget target(renderer_);
        target.resize(w, h);
        renderer_.render(s, target.framebuffer(), w, h, true);
        return {renderer_.readRadiance(), renderer_.readRays(), renderer_.readHits()};
    }

private:
    std::unique_ptr<render::HeadlessContext> context_;
    render::Renderer renderer_;
};

}  // namespace relievo::testing
