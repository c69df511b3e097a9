// Geometry images (issue 11): a 4096×4096 geometry image (in memory) at triangle size 4 into the
// macrostructure mesh with its tangent frames. Budget: ≤ 1 s on 2 cores. Counters: vertices,
// triangles, the mesh's bytes and the process's peak resident memory (input included).
#include "core/geometry/GeometryImage.hpp"
#include "core/geometry/Tangents.hpp"

#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <cmath>

using namespace relievo;

namespace {

// A gently curved wall (a cylinder section) with a round hole, so the hole path is timed too.
GeometryImage makeWall(int size) {
    Image img(size, size, 4, 1.0f);
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
            const double u = (i + 0.5) / size, v = 1.0 - (j + 0.5) / size, t = 1.2 * (u - 0.5);
            img.at(i, j, 0) = float(3.0 * std::sin(t));
            img.at(i, j, 1) = float(3.6 * v);
            img.at(i, j, 2) = float(3.0 * std::cos(t));
            if ((u - 0.7) * (u - 0.7) + (v - 0.3) * (v - 0.3) < 0.01) img.at(i, j, 3) = 0.0f;
        }
    return geometryFromImage(img, "bench-wall");
}

double peakRssMiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;  // Linux: KiB
}

std::size_t meshBytes(const Mesh& m) {
    return m.positions.size() * sizeof(glm::vec3) + m.uvs.size() * sizeof(glm::vec2) +
           m.normals.size() * sizeof(glm::vec3) + m.tangents.size() * sizeof(glm::vec4) +
           m.uvToWorld.size() * sizeof(float) + m.indices.size() * sizeof(std::uint32_t);
}

}  // namespace

static void BM_GeometryImageGrid(benchmark::State& state) {
    const int size = int(state.range(0)), k = int(state.range(1));
    const GeometryImage g = makeWall(size);
    std::size_t vertices = 0, triangles = 0, bytes = 0;
    for (auto _ : state) {
        Mesh m = buildGridMesh(g, k);
        computeTangentFrames(m, g.aspect());
        vertices = m.vertexCount();
        triangles = m.triangleCount();
        bytes = meshBytes(m);
        benchmark::DoNotOptimize(m.tangents.data());
    }
    state.counters["vertices"] = double(vertices);
    state.counters["triangles"] = double(triangles);
    state.counters["meshMiB"] = double(bytes) / (1024.0 * 1024.0);
    state.counters["peakRssMiB"] = peakRssMiB();
}
BENCHMARK(BM_GeometryImageGrid)->Args({4096, 4})->Args({4096, 20})->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_GridOnly(benchmark::State& state) {
    const GeometryImage g = makeWall(int(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(buildGridMesh(g, int(state.range(1))).indices.data());
}
BENCHMARK(BM_GridOnly)->Args({4096, 4})->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
