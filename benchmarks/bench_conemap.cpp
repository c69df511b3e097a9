// Cone map generation speed (Google Benchmark): the quadtree-pruned parallel generator, the
// brute-force reference, and the generator's parallel speed-up.
//
//   relievo-bench-conemap --benchmark_filter='BM_ConeMapFast/relaxed/(512|1024)$'
//
// Names are BM_<what>/<kind>/<size>[/threads:<n>], so a filter can pick a kind or a size. Times
// are wall-clock (UseRealTime): the generator runs on TBB worker threads, whose CPU time the
// library's per-thread CPU clock would miss. Every input is the procedural brick wall of
// makeDemoScene (a realistic height map: flat faces, bevels, deep mortar joints, noise), built
// once per size, outside the timed loops.
//
// Counters:
//   texels_per_second  texels of cone map produced per wall-clock second.
//   bytes_per_texel    estimated peak extra memory per input texel (see extraBytesPerTexel: cell
//                      bounds, their quadtree (fast generator only), gradient bounds, output).
#include "core/cones/ConeMap.hpp"
#include "core/relief/DemoScene.hpp"

#include <benchmark/benchmark.h>

#include <cstddef>
#include <map>
#include <string>

using namespace relievo;

namespace {

// The demo wall's depth at `size` texels square, built once and kept for the whole run.
// makeDemoScene needs a multiple of 64; smaller sizes (the brute force's 32) are the top-left
// crop of the 64 wall, which keeps the wall's texel-scale features (4-texel mortar, 5-texel
// bevels) the same at every size.
const Image& demoDepth(int size) {
    static std::map<int, Image> cache;
    auto it = cache.find(size);
    if (it != cache.end()) return it->second;
    Image depth;
    if (size % 64 == 0) {
        depth = makeDemoScene(size).depth;
    } else {
        const Image full = makeDemoScene(64).depth;
        depth = Image(size, size, 1);
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) depth.at(x, y) = full.at(x, y);
    }
    return cache.emplace(size, std::move(depth)).first->second;
}

// Peak extra memory (non-tiling) per texel of a W x H map, from the data structures in
// core/ConeMap.cpp (per-thread traversal stacks, a few KiB, are left out):
//   - Cells::cells_: one Bounds (5 doubles, 40 bytes) per surface cell; non-tiling there are
//     (W+1)(H+1) cells (the border cells with clamped corners included);
//   - Cells::patches_: one Patch (the cell's 4 corner depths, 32 bytes) per cell;
//   - ConeSolver::levels_ (computeConeMap only; the brute force builds no tree): the quadtree,
//     level 0 a copy of the cells' bounds, then levels halving each side (rounding up) down to
//     1x1, about (4/3)(W+1)(H+1) Bounds in all;
//   - the output: one float per texel.
// For large maps this tends to 40 + 32 + (1/3)*40 + 4 ≈ 89.3 bytes per texel with the tree,
// 76 without.
double extraBytesPerTexel(int W, int H, bool withTree) {
    constexpr double boundsBytes = 5 * sizeof(double);
    const double cells = double(W + 1) * double(H + 1);
    double treeNodes = 0;
    for (long w = W + 1, h = H + 1; withTree; w = (w + 1) / 2, h = (h + 1) / 2) {
        treeNodes += double(w) * double(h);
        if (w == 1 && h == 1) break;
    }
    if (withTree) treeNodes -= cells;  // level 0 of the quadtree is Cells::cells_ itself
    const double bytes = cells * boundsBytes        // Cells::cells_
                         + cells * 4 * sizeof(double)  // Cells::patches_
                         + treeNodes * boundsBytes  // ConeSolver::levels_ (levels 1 and up)
                         + double(W) * H * sizeof(float);  // output
    return bytes / (double(W) * H);
}

void setCounters(benchmark::State& state, const Image& depth, bool withTree) {
    const double texels = double(depth.width) * depth.height;
    state.SetItemsProcessed(state.iterations() * std::int64_t(depth.width) * depth.height);
    state.counters["texels_per_second"] = benchmark::Counter(texels, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["bytes_per_texel"] = extraBytesPerTexel(depth.width, depth.height, withTree);
}

// The fast generator on all cores (options.threads = 0).
void BM_ConeMapFast(benchmark::State& state, ConeKind kind, int size) {
    const Image& depth = demoDepth(size);
    ConeMapOptions options;
    options.kind = kind;
    for (auto _ : state) {
        Image cones = computeConeMap(depth, options);
        benchmark::DoNotOptimize(cones.pixels.data());
        benchmark::ClobberMemory();
    }
    setCounters(state, depth, true);
}

// The brute force: every texel against every cell, single-threaded, O(N^4) for an N x N map
// ((N+1)^2 cells for each of N^2 texels). Its time at a size it is too slow to run at follows
// from the largest measured one:
//   time(512) ≈ time(128) × (512/128)^4 = 256 × time(128)
// (the speed-up of the fast generator at 512 is then that estimate over BM_ConeMapFast/<kind>/512;
// compare time(64) × 16 with time(128) to check the N^4 scaling holds on this machine).
void BM_ConeMapBruteForce(benchmark::State& state, ConeKind kind, int size) {
    const Image& depth = demoDepth(size);
    ConeMapOptions options;
    options.kind = kind;
    for (auto _ : state) {
        Image cones = computeConeMapBruteForce(depth, options);
        benchmark::DoNotOptimize(cones.pixels.data());
        benchmark::ClobberMemory();
    }
    setCounters(state, depth, false);
}

// The fast generator with a fixed number of TBB threads, for the parallel speed-up.
void BM_ConeMapThreads(benchmark::State& state, ConeKind kind, int size, int threads) {
    const Image& depth = demoDepth(size);
    ConeMapOptions options;
    options.kind = kind;
    options.threads = threads;
    for (auto _ : state) {
        Image cones = computeConeMap(depth, options);
        benchmark::DoNotOptimize(cones.pixels.data());
        benchmark::ClobberMemory();
    }
    setCounters(state, depth, true);
}

void registerAll() {
    const ConeKind kinds[] = {ConeKind::Relaxed, ConeKind::Conservative};
    for (ConeKind kind : kinds)
        for (int size : {512, 1024, 2048, 4096}) {
            const std::string name = std::string("BM_ConeMapFast/") + coneKindName(kind) + "/" + std::to_string(size);
            auto* b = benchmark::RegisterBenchmark(name.c_str(), BM_ConeMapFast, kind, size);
            b->UseRealTime();
            if (size >= 2048) b->Iterations(1)->Unit(benchmark::kSecond);
            else b->Unit(benchmark::kMillisecond);
        }
    for (ConeKind kind : kinds)
        for (int size : {32, 64, 128}) {
            const std::string name = std::string("BM_ConeMapBruteForce/") + coneKindName(kind) + "/" + std::to_string(size);
            benchmark::RegisterBenchmark(name.c_str(), BM_ConeMapBruteForce, kind, size)
                ->UseRealTime()
                ->Unit(benchmark::kMillisecond);
        }
    for (int threads : {1, 2}) {
        const std::string name = "BM_ConeMapThreads/relaxed/1024/threads:" + std::to_string(threads);
        benchmark::RegisterBenchmark(name.c_str(), BM_ConeMapThreads, ConeKind::Relaxed, 1024, threads)
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
    }
}

}  // namespace

int main(int argc, char** argv) {
    registerAll();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
