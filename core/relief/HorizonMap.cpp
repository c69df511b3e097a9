#include "core/relief/HorizonMap.hpp"

#include "core/cones/ConeMap.hpp"
#include "core/Error.hpp"
#include "core/image/AtomicFile.hpp"
#include "core/io/InputFile.hpp"
#include "core/relief/HeightField.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <numbers>
#include <sstream>
#include <vector>

namespace relievo {
namespace fs = std::filesystem;

namespace {

void checkInput(const Image& depth, const HorizonMapOptions& o) {
    if (depth.empty() || depth.channels != 1) throw Error("horizon map: the depth map needs one channel");
    if (o.sectors < 4 || o.sectors > 64 || o.sectors % 4 != 0)
        throw Error("horizon map: the sector count must be a multiple of 4 from 4 to 64, got " + std::to_string(o.sectors));
    if (!(o.maxDistance >= 0.0) || !std::isfinite(o.maxDistance))
        throw Error("horizon map: the maximum distance must be 0 (the whole map) or positive");
    for (float v : depth.pixels)
        if (!std::isfinite(v)) throw Error("horizon map: the depth map holds a value that is not a number");
}

double rangeOf(const Image& depth, const HorizonMapOptions& o) {
    const double aspect = depth.aspect();
    const double whole = o.tiling ? std::max(1.0, aspect) : std::hypot(1.0, aspect);
    return o.maxDistance > 0 ? std::min(o.maxDistance, whole) : whole;
}

struct Direction {
    double du, dv;  // uv per plane width
};

std::vector<Direction> directions(int sectors, double aspect) {
    std::vector<Direction> d;
    for (int j = 0; j < sectors; ++j) {
        const double phi = 2.0 * std::numbers::pi * j / sectors;
        d.push_back({std::cos(phi), std::sin(phi) / aspect});
    }
    return d;
}

// The fast profile along one direction from the texel centre (u, v) of depth dp. Within 16
// texels the bilinear surface is sampled every ¼ texel (as the brute force does); farther out the
// step grows as r/64 (a far rise is seen within 1/64 of its distance). A profile stops as soon as
// no farther point can be steeper (the map's highest point over the distance). Measured against
// reading a minimum pyramid in the far field (never missing a thin peak, but shifting every peak by
// up to a block): the plain samples err far less on smooth maps, so they are used.
double fastSlope(const HeightField& hf, double globalMin, int W, double u, double v, double dp, const Direction& dir, double R) {
    const double texel = 1.0 / W, h0 = 0.25 * texel, kappa = 1.0 / 64.0;
    const double rise = dp - globalMin;
    if (rise <= 0) return 0.0;
    double best = 0.0;
    for (double r = h0; r <= R + 1e-12;) {
        if (best > 0 && rise <= best * r) break;  // nothing farther can be steeper
        const double d = hf.sample(u + r * dir.du, v + r * dir.dv);
        best = std::max(best, (dp - d) / r);
        if (r >= R) break;
        r = std::min(R, r + std::max(h0, kappa * r));
    }
    return best;
}

double bruteSlope(const HeightField& hf, int W, double u, double v, double dp, const Direction& dir, double R) {
    const double h = 0.25 / W;
    double best = 0.0;
    const long n = long(std::floor(R / h + 1e-9));
    for (long s = 1; s <= n; ++s) {
        const double r = s * h;
        best = std::max(best, (dp - hf.sample(u + r * dir.du, v + r * dir.dv)) / r);
    }
    if (double(n) * h < R) best = std::max(best, (dp - hf.sample(u + R * dir.du, v + R * dir.dv)) / R);
    return best;
}

std::uint64_t fnv(const void* data, std::size_t bytes, std::uint64_t h = 1469598103934665603ull) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

constexpr char magic[8] = {'R', 'L', 'V', 'H', 'Z', 'N', '0', '1'};

struct Header {
    char magic[8];
    std::int32_t version, width, height, sectors, tiling, pad;
    double maxDistance;
    std::uint64_t sourceHash, dataHash;
};
static_assert(sizeof(Header) == 56);

}  // namespace

HorizonMap computeHorizonMapBruteForce(const Image& depth, const HorizonMapOptions& o) {
    checkInput(depth, o);
    const HeightField hf(depth, o.tiling);
    const int W = depth.width, H = depth.height, S = o.sectors;
    const double R = rangeOf(depth, o);
    const auto dirs = directions(S, depth.aspect());
    HorizonMap m{Image(W, H, S)};
    for (int y = 0; y < H; ++y)
        for (int i = 0; i < W; ++i) {
            const int k = H - 1 - y;
            const double u = (i + 0.5) / W, v = (k + 0.5) / H, dp = depth.at(i, y);
            for (int j = 0; j < S; ++j) m.slopes.at(i, y, j) = float(bruteSlope(hf, W, u, v, dp, dirs[std::size_t(j)], R));
        }
    return m;
}

HorizonMap computeHorizonMap(const Image& depth, const HorizonMapOptions& o, Progress* progress) {
    checkInput(depth, o);
    step(progress, 0.0);
    const HeightField hf(depth, o.tiling);
    double globalMin = 1e30;
    for (float v : depth.pixels) globalMin = std::min(globalMin, double(v));
    const int W = depth.width, H = depth.height, S = o.sectors;
    const double R = rangeOf(depth, o);
    const auto dirs = directions(S, depth.aspect());
    HorizonMap m{Image(W, H, S)};
    std::atomic<bool> stop{false};
    std::atomic<int> rowsDone{0};
    std::mutex reportMutex;
    auto work = [&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, H, 1), [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y != rows.end(); ++y) {
                if (stop.load(std::memory_order_relaxed)) return;
                if (progress && progress->cancelled()) {
                    stop = true;
                    return;
                }
                const int k = H - 1 - y;
                for (int i = 0; i < W; ++i) {
                    const double u = (i + 0.5) / W, v = (k + 0.5) / H, dp = depth.at(i, y);
                    for (int j = 0; j < S; ++j)
                        m.slopes.at(i, y, j) = float(fastSlope(hf, globalMin, W, u, v, dp, dirs[std::size_t(j)], R));
                }
                const int done = ++rowsDone;
                if (progress) {
                    std::lock_guard<std::mutex> lock(reportMutex);
                    if (progress->cancelled()) stop = true;
                    else progress->report(double(done) / H);
                }
            }
        });
    };
    if (o.threads > 0) {
        tbb::task_arena arena(o.threads);
        arena.execute(work);
    } else {
        work();
    }
    if (stop) throw Cancelled();
    step(progress, 1.0);
    return m;
}

double horizonSlopeAt(const HorizonMap& map, bool tiling, double u, double v, double phi) {
    const Image& s = map.slopes;
    const int S = s.channels, W = s.width, H = s.height;
    double a = phi / (2.0 * std::numbers::pi) * S;
    a -= S * std::floor(a / S);
    int j0 = int(std::floor(a));
    const double f = a - j0;
    j0 %= S;
    const int j1 = (j0 + 1) % S;
    auto texel = [&](int i, int k, int j) {
        if (tiling) {
            i = ((i % W) + W) % W;
            k = ((k % H) + H) % H;
        } else {
            i = std::clamp(i, 0, W - 1);
            k = std::clamp(k, 0, H - 1);
        }
        return double(s.at(i, H - 1 - k, j));
    };
    const double X = u * W - 0.5, Y = v * H - 0.5;
    const int i = int(std::floor(X)), k = int(std::floor(Y));
    const double fx = X - i, fy = Y - k;
    auto bil = [&](int j) {
        return (texel(i, k, j) * (1 - fx) + texel(i + 1, k, j) * fx) * (1 - fy) +
               (texel(i, k + 1, j) * (1 - fx) + texel(i + 1, k + 1, j) * fx) * fy;
    };
    return (1 - f) * bil(j0) + f * bil(j1);
}

void writeHorizonMapFile(const std::string& path, const HorizonMap& map, const HorizonMapOptions& o, std::uint64_t sourceHash) {
    Header h{};
    std::memcpy(h.magic, magic, 8);
    h.version = horizonDefinitionVersion;
    h.width = map.slopes.width;
    h.height = map.slopes.height;
    h.sectors = map.slopes.channels;
    h.tiling = o.tiling ? 1 : 0;
    h.maxDistance = o.maxDistance;
    h.sourceHash = sourceHash;
    h.dataHash = fnv(map.slopes.pixels.data(), map.slopes.pixels.size() * sizeof(float));
    std::string out(sizeof h + map.slopes.pixels.size() * sizeof(float), '\0');
    std::memcpy(out.data(), &h, sizeof h);
    std::memcpy(out.data() + sizeof h, map.slopes.pixels.data(), map.slopes.pixels.size() * sizeof(float));
    writeFileAtomically(path, out);
}

HorizonMap readHorizonMapFile(const std::string& path, HorizonMapOptions* options, std::uint64_t* sourceHash) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(quotedPath(path) + ": cannot be opened");
    Header h{};
    f.read(reinterpret_cast<char*>(&h), sizeof h);
    if (!f || std::memcmp(h.magic, magic, 8) != 0) throw Error(quotedPath(path) + ": not a horizon map (no RLVHZN01 header)");
    if (h.version != horizonDefinitionVersion)
        throw Error(quotedPath(path) + ": a horizon map of version " + std::to_string(h.version) + ", this build reads version " +
                    std::to_string(horizonDefinitionVersion));
    if (h.width < 1 || h.height < 1 || h.width > 65536 || h.height > 65536 || h.sectors < 4 || h.sectors > 64 || h.sectors % 4)
        throw Error(quotedPath(path) + ": the horizon map's header has an impossible size or sector count");
    HorizonMap m{Image(h.width, h.height, h.sectors)};
    f.read(reinterpret_cast<char*>(m.slopes.pixels.data()), std::streamsize(m.slopes.pixels.size() * sizeof(float)));
    if (!f) throw Error(quotedPath(path) + ": the horizon map is truncated");
    if (fnv(m.slopes.pixels.data(), m.slopes.pixels.size() * sizeof(float)) != h.dataHash)
        throw Error(quotedPath(path) + ": the horizon map's data does not match its checksum (damaged)");
    for (float v : m.slopes.pixels)
        if (!std::isfinite(v) || v < 0) throw Error(quotedPath(path) + ": the horizon map holds a negative or invalid slope");
    if (options) {
        options->sectors = h.sectors;
        options->tiling = h.tiling != 0;
        options->maxDistance = h.maxDistance;
    }
    if (sourceHash) *sourceHash = h.sourceHash;
    return m;
}

HorizonMap horizonMapFor(const Image& depth, const HorizonMapOptions& o, const std::string& cacheFolder, Progress* progress,
                         bool* fromCache, std::string* message) {
    if (fromCache) *fromCache = false;
    checkInput(depth, o);
    std::string path;
    const std::uint64_t source = hashDepth(depth);
    if (!cacheFolder.empty()) {
        std::uint64_t key = source;
        auto mix = [&](std::uint64_t v) { key = (key ^ v) * 1099511628211ull; };
        mix(std::uint64_t(o.sectors));
        mix(o.tiling ? 3 : 5);
        mix(std::uint64_t(std::llround(o.maxDistance * 1e6)));
        mix(std::uint64_t(horizonDefinitionVersion));
        char name[40];
        std::snprintf(name, sizeof name, "horizon-%016llx.rhz", static_cast<unsigned long long>(key));
        path = (fs::path(cacheFolder) / name).string();
        std::error_code ec;
        if (fs::exists(path, ec)) {
            try {
                HorizonMapOptions stored;
                std::uint64_t storedHash = 0;
                HorizonMap m = readHorizonMapFile(path, &stored, &storedHash);
                if (storedHash == source && stored.sectors == o.sectors && stored.tiling == o.tiling &&
                    stored.maxDistance == o.maxDistance && m.slopes.width == depth.width && m.slopes.height == depth.height) {
                    if (fromCache) *fromCache = true;
                    step(progress, 1.0);
                    return m;
                }
                if (message) *message = quotedPath(path) + ": a cached horizon map of other data; recomputed";
            } catch (const Error& e) {
                if (message) *message = std::string(e.what()) + "; recomputed";
            }
            fs::remove(path, ec);
        }
    }
    HorizonMap m = computeHorizonMap(depth, o, progress);
    if (!path.empty()) {
        std::error_code ec;
        fs::create_directories(cacheFolder, ec);
        try {
            if (!ec) writeHorizonMapFile(path, m, o, source);
        } catch (const Error&) {
            // a cache that cannot be written is only a missed speed-up
        }
    }
    return m;
}

}  // namespace relievo
