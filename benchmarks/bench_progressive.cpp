// Progressive light-set frames (Renderer::renderProgressive), headless through OSMesa: how soon
// the first picture is there after a change, how long one slice of the event loop's budget
// really takes, and how long the whole picture takes compared with the one-pass render().
//
//   relievo-bench-progressive --benchmark_filter='BM_Progressive/800/128'
//
// Names are BM_<what>/<size>/<lights>. Every case lights the demo wall (makeDemoScene(256),
// relief mapping, shadows on) with a median-cut light set of a synthetic 64 x 32 probe with a
// sun, so the sun is the strongest light. Times are wall-clock (UseRealTime): GL work on
// llvmpipe runs on its own threads. One iteration is one whole picture.
//
// Counters (BM_Progressive):
//   first_ms      the first call after the change (the preview, then chunks up to the budget)
//   slice_max_ms  the longest call of the picture (the budget is 40 ms)
//   slice_mean_ms the mean call
//   slices        calls until complete
//   complete_s    GL work of the picture, all calls together
//   ns_per_unit   the cost model's estimate at the end (ns per pixel per shadowed light)
//   differ_share  share of pixels whose 8-bit display value differs by more than 3 from the
//                 one-pass render (it must stay near 0)
// BM_OnePass: the one-pass render() of the same frame, for comparison.
#include "core/image/NormalMap.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/relief/DemoScene.hpp"
#include "render/HeadlessContext.hpp"
#include "render/Renderer.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>

using namespace relievo;

namespace {

Image sunProbe(int w, int h) {
    Image p(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double v = (y + 0.5) / h;  // 0 = zenith
            const bool sun = std::abs(x - w * 0.3) <= 1.0 && std::abs(y - h * 0.25) <= 1.0;
            const double sky = v < 0.5 ? 1.0 - v : 0.05;
            p.at(x, y, 0) = float(sun ? 2000.0 : 0.4 * sky);
            p.at(x, y, 1) = float(sun ? 1800.0 : 0.6 * sky);
            p.at(x, y, 2) = float(sun ? 1500.0 : 1.0 * sky);
        }
    return p;
}

struct Setup {
    std::unique_ptr<render::HeadlessContext> context = std::make_unique<render::HeadlessContext>();
    render::Renderer renderer;
    Image probe = sunProbe(64, 32);
    int lights = -1;
    Setup() {
        renderer.initialize(render::HeadlessContext::loader(), &render::HeadlessContext::currentContext);
        const DemoScene demo = makeDemoScene(256);
        renderer.setScene({demo.depth, computeNormals(demo.depth, 0.075, false), demo.color});
        renderer.setSH9(projectSH9(probe));
        renderer.compileAll();
    }
    ~Setup() { renderer.release(); }
    void useLights(int n) {
        if (n == lights) return;
        renderer.setLightSet(medianCut(probe, n).lights);
        lights = n;
    }
};

Setup& setup() {
    static Setup s;
    return s;
}

render::RenderSettings settings() {
    render::RenderSettings s;
    s.method = Method::Relief;
    s.lighting = LightingMode::LightSet;
    s.camera.elevation = 50.0;
    s.camera.distance = 1.4;
    return s;
}

std::vector<unsigned char> readRgb(render::Renderer& r, unsigned fbo) {
    const Image img = r.readDisplay(fbo);
    std::vector<unsigned char> out(img.pixels.size());
    for (std::size_t i = 0; i < img.pixels.size(); ++i) out[i] = (unsigned char)std::lround(img.pixels[i] * 255.0f);
    return out;
}

void BM_Progressive(benchmark::State& state) {
    const int size = int(state.range(0)), lights = int(state.range(1));
    Setup& g = setup();
    g.useLights(lights);
    render::OffscreenTarget target(g.renderer);
    target.resize(size, size);
    render::RenderSettings s = settings();
    const render::Renderer::Rect rect{0, 0, size, size};
    double first = 0, worst = 0, sum = 0, work = 0;
    int slices = 0;
    for (auto _ : state) {
        s.camera.azimuth += 1.0;  // a change: the picture starts afresh
        const auto t0 = std::chrono::steady_clock::now();
        slices = 0;
        worst = sum = 0;
        for (;;) {
            const auto a = std::chrono::steady_clock::now();
            const auto st = g.renderer.renderProgressive(s, target.framebuffer(), rect);
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
            if (slices == 0) first = ms;
            worst = std::max(worst, ms);
            sum += ms;
            ++slices;
            work = st.pictureMilliseconds;
            if (st.complete) break;
        }
        state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const auto progressive = readRgb(g.renderer, target.framebuffer());
    g.renderer.render(s, target.framebuffer(), size, size);
    const auto onePass = readRgb(g.renderer, target.framebuffer());
    std::size_t differ = 0;
    for (std::size_t i = 0; i + 2 < onePass.size(); i += 3) {
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(onePass[i + c]) - int(progressive[i + c])));
        differ += d > 3 ? 1 : 0;
    }
    state.counters["first_ms"] = first;
    state.counters["slice_max_ms"] = worst;
    state.counters["slice_mean_ms"] = sum / std::max(slices, 1);
    state.counters["slices"] = slices;
    state.counters["complete_s"] = work / 1000.0;
    state.counters["ns_per_unit"] = g.renderer.progressiveCostNanoseconds();
    state.counters["differ_share"] = double(differ) / double(std::max<std::size_t>(onePass.size() / 3, 1));
}

void BM_OnePass(benchmark::State& state) {
    const int size = int(state.range(0)), lights = int(state.range(1));
    Setup& g = setup();
    g.useLights(lights);
    render::OffscreenTarget target(g.renderer);
    target.resize(size, size);
    render::RenderSettings s = settings();
    for (auto _ : state) {
        s.camera.azimuth += 1.0;
        const auto t0 = std::chrono::steady_clock::now();
        g.renderer.render(s, target.framebuffer(), size, size);
        state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
}

}  // namespace

BENCHMARK(BM_Progressive)->Args({320, 128})->Args({800, 128})->Args({800, 1024})->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OnePass)->Args({320, 128})->Args({800, 128})->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
