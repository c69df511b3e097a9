#pragma once
// GL_TIME_ELAPSED over a few frames in flight: a frame's result is read once the driver says it
// is available, so a frame that does not ask to wait never stalls on the GPU.
#include "render/GlObjects.hpp"
#include "render/Renderer.hpp"

#include <array>
#include <cstdint>

namespace relievo::render {

class GpuTimer {
public:
    void create(const GlContext& context);
    void release();

    // Starts timing the next frame. Without `mayWait`, when every query is still in flight the
    // frame goes untimed rather than waiting; with it, waits for the oldest.
    bool begin(const GladGLContext& gl, bool mayWait);
    void end(const GladGLContext& gl);
    // Waits for the result of the frame just ended.
    void wait(const GladGLContext& gl);
    // The newest finished frame's time and how many frames ago it began.
    FrameStats stats() const;

private:
    void collect(const GladGLContext& gl);
    void read(const GladGLContext& gl, int i);

    std::array<GlQuery, 4> queries_;
    std::array<bool, 4> pending_{};
    std::array<std::uint64_t, 4> frameOf_{};
    int next_ = 0, last_ = 0;
    std::uint64_t frame_ = 0, lastFrame_ = 0;
    double lastMs_ = -1.0;
};

}  // namespace relievo::render
