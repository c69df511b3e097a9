// Method maxmip (ALGORITHMS.md §3.11), Google Benchmark: the minimum-depth pyramid's build time
// (what Renderer::setScene adds to a scene change) and the CPU trace against HeightField::firstHit
// on the same rays.
//
//   relievo-bench-maxmip --benchmark_filter='BM_MaxMipBuild/(512|2048|4096)$'
//
// Inputs: the rough rock map of core/relief/RoughMaps at each size, built once outside the timed
// loops. Times are wall-clock (UseRealTime): big levels are built on TBB worker threads.
//
// Counters:
//   texels_per_second  depth texels turned into pyramid per wall-clock second (build).
//   rays_per_second    rays traced to their exact hit (trace).
//   visits_per_ray     pyramid nodes visited per ray (trace).
#include "core/relief/MaxMip.hpp"
#include "core/relief/RoughMaps.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <random>
#include <vector>

using namespace relievo;

namespace {

const Image& rock(int size) {
    static std::map<int, Image> cache;
    auto it = cache.find(size);
    if (it == cache.end()) it = cache.emplace(size, makeRoughMap(RoughMap::Rock, size, 1)).first;
    return it->second;
}

void BM_MaxMipBuild(benchmark::State& state) {
    const Image& d = rock(int(state.range(0)));
    for (auto _ : state) {
        MaxMipPyramid p(d);
        benchmark::DoNotOptimize(p.at(p.levels() - 1, 0, 0));
    }
    state.counters["texels_per_second"] =
        benchmark::Counter(double(d.width) * d.height * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MaxMipBuild)->Arg(512)->Arg(2048)->Arg(4096)->Unit(benchmark::kMillisecond)->UseRealTime();

// 4096 rays at EL 45 over a 1024² rock, depth scale 0.1; range(1) = 1: the pyramid, 0: firstHit.
void BM_Trace(benchmark::State& state) {
    const Image& d = rock(int(state.range(0)));
    const HeightField field(d, true);
    const MaxMipPyramid pyramid(d);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::vector<ReliefRay> rays(4096);
    for (ReliefRay& r : rays) {
        const double az = 6.283185307179586 * U(rng);
        r = {U(rng), U(rng), 0.1 * std::cos(az), 0.1 * std::sin(az)};
    }
    long long visits = 0;
    for (auto _ : state)
        for (const ReliefRay& r : rays) {
            if (state.range(1)) {
                const MaxMipTrace t = traceMaxMip(field, pyramid, r);
                visits += t.iterations;
                benchmark::DoNotOptimize(t.hit.t);
            } else {
                benchmark::DoNotOptimize(field.firstHit(r).t);
            }
        }
    const double n = double(rays.size()) * double(state.iterations());
    state.counters["rays_per_second"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
    state.counters["visits_per_ray"] = double(visits) / n;
}
BENCHMARK(BM_Trace)->Args({1024, 1})->Args({1024, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
