#include "core/cones/ConeMapFile.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace relievo {
namespace fs = std::filesystem;

namespace {

std::string hex(std::uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
    return buf;
}

std::uint64_t parseHex(const std::string& s, bool& ok) {
    ok = !s.empty() && s.size() <= 16 && s.find_first_not_of("0123456789abcdef") == std::string::npos;
    return ok ? std::strtoull(s.c_str(), nullptr, 16) : 0;
}

int channelIndex(const ImageInfo& info, const char* name) {
    auto it = std::find(info.channelNames.begin(), info.channelNames.end(), name);
    return it == info.channelNames.end() ? -1 : int(it - info.channelNames.begin());
}

}  // namespace

void writeConeMapFile(const std::string& path, const ConeMapFile& f) {
    Image out(f.depth.width, f.depth.height, 4);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            out.at(x, y, 0) = f.normals.at(x, y, 0);
            out.at(x, y, 1) = f.normals.at(x, y, 1);
            out.at(x, y, 2) = f.cone.at(x, y, 0);
            out.at(x, y, 3) = f.depth.at(x, y, 0);
        }
    writeImage(path, out,
               {PixelFormat::Float,
                {"normal.x", "normal.y", "cone", "depth"},
                {{"relievo:cone_kind", coneKindName(f.kind)},
                 {"relievo:tiling", f.tiling ? "1" : "0"},
                 {"relievo:source_hash", hex(f.sourceHash)},
                 {"relievo:cone_definition", std::to_string(coneDefinitionVersion)}}});
}

ConeMapFile readConeMapFile(const std::string& path) {
    ImageInfo info;
    Image img = readImage(path, &info);
    const int nx = channelIndex(info, "normal.x"), ny = channelIndex(info, "normal.y");
    const int cc = channelIndex(info, "cone"), dc = channelIndex(info, "depth");
    if (nx < 0 || ny < 0 || cc < 0 || dc < 0)
        throw Error(quotedPath(path) + ": not a cone map (it needs the channels normal.x, normal.y, cone and depth)");
    ConeMapFile f;
    auto kind = info.attributes.find("relievo:cone_kind");
    if (kind == info.attributes.end() || (kind->second != "relaxed" && kind->second != "conservative"))
        throw Error(quotedPath(path) + ": not a cone map (no relievo:cone_kind attribute of relaxed or conservative)");
    f.kind = kind->second == "relaxed" ? ConeKind::Relaxed : ConeKind::Conservative;
    auto tiling = info.attributes.find("relievo:tiling");
    f.tiling = tiling != info.attributes.end() && tiling->second == "1";
    auto hash = info.attributes.find("relievo:source_hash");
    bool ok = false;
    if (hash != info.attributes.end()) f.sourceHash = parseHex(hash->second, ok);
    if (!ok) throw Error(quotedPath(path) + ": the cone map has no valid relievo:source_hash attribute");
    f.depth = Image(img.width, img.height, 1);
    f.cone = Image(img.width, img.height, 1);
    f.normals = Image(img.width, img.height, 3);
    std::size_t bad = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const float d = img.at(x, y, dc), c = img.at(x, y, cc), a = img.at(x, y, nx), b = img.at(x, y, ny);
            if (!std::isfinite(d) || !std::isfinite(c) || !std::isfinite(a) || !std::isfinite(b) || d < 0 || d > 1 || c < 0)
                ++bad;
            f.depth.at(x, y) = d;
            f.cone.at(x, y) = c;
            f.normals.at(x, y, 0) = a;
            f.normals.at(x, y, 1) = b;
            f.normals.at(x, y, 2) = std::sqrt(std::max(0.0f, 1.0f - a * a - b * b));
        }
    if (bad) throw Error(quotedPath(path) + ": " + std::to_string(bad) + " texels hold invalid values (NaN, depth outside [0,1] or a negative cone)");
    return f;
}

Image packConeRelief8(const ConeMapFile& f) {
    Image out(f.depth.width, f.depth.height, 4);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            out.at(x, y, 0) = std::clamp(f.normals.at(x, y, 0) * 0.5f + 0.5f, 0.0f, 1.0f);
            out.at(x, y, 1) = std::clamp(f.normals.at(x, y, 1) * 0.5f + 0.5f, 0.0f, 1.0f);
            // Quantise sqrt(ratio) down to the 8-bit code below it: the stored cone never widens.
            const double q = std::floor(std::sqrt(std::clamp(double(f.cone.at(x, y)), 0.0, 1.0)) * 255.0 + 1e-9) / 255.0;
            out.at(x, y, 2) = float(q);
            out.at(x, y, 3) = f.depth.at(x, y);
        }
    return out;
}

ConeCache::ConeCache(std::string folder, std::uint64_t maxBytes) : folder_(std::move(folder)), maxBytes_(maxBytes) {}

std::string ConeCache::defaultFolder() {
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return (fs::path(xdg) / "relievo").string();
    if (const char* home = std::getenv("HOME"); home && *home) return (fs::path(home) / ".cache" / "relievo").string();
    return (fs::temp_directory_path() / "relievo-cache").string();
}

std::string ConeCache::key(const Image& depth, const ConeMapOptions& o) const {
    std::uint64_t h = hashDepth(depth);
    auto mix = [&](std::uint64_t v) { h = (h ^ v) * 1099511628211ull; };
    mix(std::uint64_t(o.kind == ConeKind::Relaxed ? 1 : 2));
    mix(o.tiling ? 3 : 5);
    mix(std::uint64_t(std::llround(o.maxRatio * 1e6)));
    mix(std::uint64_t(coneDefinitionVersion));
    return std::string(coneKindName(o.kind)) + "-" + hex(h);
}

std::string ConeCache::pathFor(const std::string& key) const { return (fs::path(folder_) / (key + ".exr")).string(); }

std::optional<Image> ConeCache::load(const std::string& key, const Image& depth, const ConeMapOptions& o) const {
    const std::string path = pathFor(key);
    std::error_code ec;
    if (!fs::exists(path, ec)) return std::nullopt;
    try {
        ImageInfo info;
        Image cone = readImage(path, &info);
        const auto attr = [&](const char* k) {
            auto it = info.attributes.find(k);
            return it == info.attributes.end() ? std::string() : it->second;
        };
        const bool matches = cone.width == depth.width && cone.height == depth.height && cone.channels == 1 &&
                             attr("relievo:cone_kind") == coneKindName(o.kind) &&
                             attr("relievo:tiling") == (o.tiling ? "1" : "0") &&
                             attr("relievo:source_hash") == hex(hashDepth(depth)) &&
                             attr("relievo:cone_definition") == std::to_string(coneDefinitionVersion) &&
                             attr("relievo:data_hash") == hex(hashDepth(cone));
        if (matches) {
            fs::last_write_time(path, fs::file_time_type::clock::now(), ec);  // recently used
            return cone;
        }
    } catch (const Error&) {
    }
    fs::remove(path, ec);  // damaged or mismatched: never trusted
    return std::nullopt;
}

void ConeCache::store(const std::string& key, const Image& cone, const Image& depth, const ConeMapOptions& o) const {
    std::error_code ec;
    fs::create_directories(folder_, ec);
    if (ec) return;  // a cache that cannot be written is only a missed speed-up
    try {
        writeImage(pathFor(key), cone,
                   {PixelFormat::Float,
                    {"cone"},
                    {{"relievo:cone_kind", coneKindName(o.kind)},
                     {"relievo:tiling", o.tiling ? "1" : "0"},
                     {"relievo:source_hash", hex(hashDepth(depth))},
                     {"relievo:cone_definition", std::to_string(coneDefinitionVersion)},
                     {"relievo:data_hash", hex(hashDepth(cone))}}});
    } catch (const Error&) {
        return;
    }
    evict();
}

void ConeCache::evict() const {
    std::error_code ec;
    std::vector<std::pair<fs::file_time_type, fs::path>> entries;
    std::uint64_t total = 0;
    for (const auto& e : fs::directory_iterator(folder_, ec)) {
        if (!e.is_regular_file(ec) || e.path().extension() != ".exr") continue;
        total += e.file_size(ec);
        entries.push_back({e.last_write_time(ec), e.path()});
    }
    std::sort(entries.begin(), entries.end());
    for (const auto& [time, path] : entries) {
        if (total <= maxBytes_) break;
        const std::uint64_t size = fs::file_size(path, ec);
        if (fs::remove(path, ec)) total -= size;
    }
}

Image coneMapFor(const Image& depth, const ConeMapOptions& o, ConeCache* cache, Progress* progress, bool* fromCache) {
    if (fromCache) *fromCache = false;
    std::string key;
    if (cache) {
        key = cache->key(depth, o);
        if (auto hit = cache->load(key, depth, o)) {
            if (fromCache) *fromCache = true;
            step(progress, 1.0);
            return *hit;
        }
    }
    Image cone = computeConeMap(depth, o, progress);
    if (cache) cache->store(key, cone, depth, o);
    return cone;
}

}  // namespace relievo
