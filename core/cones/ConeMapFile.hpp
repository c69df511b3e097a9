#pragma once
// Cone maps on disk: the exported cone relief texture and the user's cache of computed maps.
#include "core/cones/ConeMap.hpp"
#include "core/image/ImageIO.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace relievo {

// Version of the cone definition (ConeMap.hpp); cache entries of another version are ignored.
inline constexpr int coneDefinitionVersion = 2;

// An exported cone map: 32-bit float EXR, channels normal.x normal.y cone depth, attributes
// relievo:cone_kind, relievo:tiling, relievo:source_hash (of the depth it was made from).
struct ConeMapFile {
    Image depth;    // 1 channel, as normalised and inverted
    Image normals;  // 3 channels (z = sqrt(1 - x² - y²))
    Image cone;     // 1 channel
    ConeKind kind = ConeKind::Relaxed;
    bool tiling = false;
    std::uint64_t sourceHash = 0;
};

void writeConeMapFile(const std::string& path, const ConeMapFile& file);
// Throws Error naming the file when it is not a cone map (channels, attributes, bad values).
ConeMapFile readConeMapFile(const std::string& path);

// 8-bit export (ALGORITHMS.md §2): RGB = (normal.xy + 1)/2 and sqrt(ratio), A = depth; the ratio's square
// root is quantised downward so a cone never widens.
Image packConeRelief8(const ConeMapFile& file);

// Computed cone maps under $XDG_CACHE_HOME/relievo (else ~/.cache/relievo), keyed by the depth
// data and every parameter that changes the map. Entries carry a checksum of their data: a
// damaged or mismatched entry is recomputed, never trusted. Oldest entries go first when the
// cache grows over its limit.
class ConeCache {
public:
    explicit ConeCache(std::string folder = defaultFolder(), std::uint64_t maxBytes = 2ull << 30);
    static std::string defaultFolder();

    std::string key(const Image& depth, const ConeMapOptions& options) const;
    std::string pathFor(const std::string& key) const;
    std::optional<Image> load(const std::string& key, const Image& depth, const ConeMapOptions& options) const;
    void store(const std::string& key, const Image& cone, const Image& depth, const ConeMapOptions& options) const;
    const std::string& folder() const { return folder_; }

private:
    void evict() const;
    std::string folder_;
    std::uint64_t maxBytes_;
};

// The cone map for `depth`: from the cache when a valid entry exists, else computed (and stored).
// `fromCache` tells which happened. Throws Cancelled when asked; nothing is stored then.
Image coneMapFor(const Image& depth, const ConeMapOptions& options, ConeCache* cache, Progress* progress = nullptr,
                 bool* fromCache = nullptr);

}  // namespace relievo
