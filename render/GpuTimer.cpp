#include "render/GpuTimer.hpp"

namespace relievo::render {

void GpuTimer::create(const GlContext& c) {
    for (auto& q : queries_) q = createQuery(c, GL_TIME_ELAPSED);
    pending_.fill(false);
    next_ = last_ = 0;
    frame_ = lastFrame_ = 0;
    lastMs_ = -1.0;
}

void GpuTimer::release() {
    for (auto& q : queries_) q.reset();
    pending_.fill(false);
}

bool GpuTimer::begin(const GladGLContext& gl, bool mayWait) {
    ++frame_;
    collect(gl);
    if (pending_[next_]) {
        if (!mayWait) return false;
        read(gl, next_);
    }
    gl.BeginQuery(GL_TIME_ELAPSED, queries_[next_].get());
    return true;
}

void GpuTimer::end(const GladGLContext& gl) {
    gl.EndQuery(GL_TIME_ELAPSED);
    pending_[next_] = true;
    frameOf_[next_] = frame_;
    last_ = next_;
    next_ = (next_ + 1) % int(queries_.size());
}

void GpuTimer::wait(const GladGLContext& gl) {
    if (pending_[last_] && frameOf_[last_] == frame_) read(gl, last_);
}

FrameStats GpuTimer::stats() const {
    if (lastMs_ < 0.0) return {};
    return FrameStats{lastMs_, int(frame_ - lastFrame_)};
}

void GpuTimer::collect(const GladGLContext& gl) {
    for (int i = 0; i < int(queries_.size()); ++i) {
        if (!pending_[i]) continue;
        GLint available = 0;
        gl.GetQueryObjectiv(queries_[i].get(), GL_QUERY_RESULT_AVAILABLE, &available);
        if (available) read(gl, i);
    }
}

// Only for a query known to be available, or where the caller may wait.
void GpuTimer::read(const GladGLContext& gl, int i) {
    GLuint64 ns = 0;
    gl.GetQueryObjectui64v(queries_[i].get(), GL_QUERY_RESULT, &ns);
    pending_[i] = false;
    if (frameOf_[i] >= lastFrame_) {
        lastFrame_ = frameOf_[i];
        lastMs_ = double(ns) * 1e-6;
    }
}

}  // namespace relievo::render
