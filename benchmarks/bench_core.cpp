// Core algorithms' speed (Google Benchmark). Renderer timings come from `relievo-cli bench`.
#include "core/relief/DemoScene.hpp"
#include "core/relief/HeightField.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/image/NormalMap.hpp"
#include "core/lighting/Probe.hpp"

#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <thread>

using namespace relievo;

static void BM_SobelNormals(benchmark::State& state) {
    const DemoScene demo = makeDemoScene(int(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(computeNormals(demo.depth, 0.075, false));
    state.SetItemsProcessed(state.iterations() * demo.depth.width * demo.depth.height);
}
BENCHMARK(BM_SobelNormals)->Arg(384)->Arg(1024)->Unit(benchmark::kMillisecond);

// Exact first intersection (the ground truth) per ray at two viewing elevations.
static void BM_ExactFirstHit(benchmark::State& state) {
    const DemoScene demo = makeDemoScene(512);
    const HeightField field(demo.depth, false);
    const double elevation = double(state.range(0)) * 3.14159265358979 / 180.0;
    const double reach = 0.075 / std::tan(elevation);  // horizontal uv travel per unit depth
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uv(0.2, 0.8), angle(0.0, 6.283185307);
    std::vector<ReliefRay> rays(4096);
    for (auto& r : rays) {
        const double a = angle(rng);
        r = {uv(rng), uv(rng), reach * std::cos(a), reach * std::sin(a)};
    }
    std::size_t i = 0;
    for (auto _ : state) benchmark::DoNotOptimize(field.firstHit(rays[i++ % rays.size()]));
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ExactFirstHit)->Arg(60)->Arg(15);

static void BM_DemoScene(benchmark::State& state) {
    for (auto _ : state) benchmark::DoNotOptimize(makeDemoScene(384));
}
BENCHMARK(BM_DemoScene)->Unit(benchmark::kMillisecond);

// Median cut of 1024 lights, band table and region sums included (targets: 2048x1024 <= 20 ms,
// 8192x4096 <= 400 ms). Warm: the same probe every iteration, the table's memory kept by the
// thread. Cold: what opening a probe meets, a probe just copied into fresh memory (the copy not
// timed) and a new thread, so that nothing of the last iteration's table or caches is reused.
static void BM_MedianCut1024(benchmark::State& state) {
    const int w = int(state.range(0));
    const Image sky = makeSkyProbe(w, w / 2);
    for (auto _ : state) benchmark::DoNotOptimize(medianCut(sky, 1024));
}
BENCHMARK(BM_MedianCut1024)->Arg(2048)->Arg(8192)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_MedianCut1024Cold(benchmark::State& state) {
    const int w = int(state.range(0));
    const Image sky = makeSkyProbe(w, w / 2);
    for (auto _ : state) {
        state.PauseTiming();
        auto fresh = std::make_unique<Image>(sky);
        state.ResumeTiming();
        std::thread([&] { benchmark::DoNotOptimize(medianCut(*fresh, 1024)); }).join();
        state.PauseTiming();
        fresh.reset();
        state.ResumeTiming();
    }
}
BENCHMARK(BM_MedianCut1024Cold)->Arg(2048)->Arg(8192)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
