// Renderer's uploads in steps (ARCHITECTURE.md, "Progressive frames": scenes and cone maps in
// steps): beginScene/continueScene and beginConeMap/continueConeMap, and setScene/setConeMap as
// the same steps with no budget.
#include "render/RendererImpl.hpp"

namespace relievo::render {

bool Renderer::Impl::uploadRows(const GlTexture& tex, const Image& img, int& row, Clock::time_point deadline) {
    const GLenum formats[] = {GL_RED, GL_RED, GL_RG, GL_RGB, GL_RGBA};
    gl().PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    const std::size_t rowFloats = std::size_t(img.width) * img.channels;
    do {
        const int end = std::min(img.height, row + 16);
        for (; row < end; ++row)
            gl().TextureSubImage2D(tex.get(), 0, 0, img.height - 1 - row, img.width, 1, formats[img.channels], GL_FLOAT,
                                   img.pixels.data() + rowFloats * std::size_t(row));
    } while (row < img.height && Clock::now() < deadline);
    return row >= img.height;
}

void Renderer::setScene(const SceneTextures& scene) {
    beginScene(std::shared_ptr<const SceneTextures>(std::shared_ptr<const SceneTextures>(), &scene));  // not owned
    d->upload->held = false;
    try {
        continueScene(std::numeric_limits<double>::infinity());
    } catch (...) {
        d->upload.reset();  // it points at the caller's scene
        throw;
    }
}

namespace {
// Full mip chains (mean-filtered by GenerateTextureMipmap): the colour and normal maps are read
// trilinearly over the pixel's footprint, the depth at the footprint's level (ALGORITHMS.md
// §3.10). With filtering off the scene samplers read level 0 only.
int mipLevels(const Image& img) { return 1 + int(std::floor(std::log2(double(std::max(img.width, img.height))))); }
}  // namespace

void Renderer::beginScene(std::shared_ptr<const SceneTextures> scene) {
    if (!d->ready) throw Error("renderer used before initialize()");
    if (!scene) throw Error("renderer: no scene");
    if (scene->depth.empty() || scene->depth.channels != 1) throw Error("renderer: the depth texture needs 1 channel");
    if (scene->normals.empty() || scene->normals.channels != 3) throw Error("renderer: the normal texture needs 3 channels");
    d->upload.reset();
    for (auto& c : d->coneUpload) c.reset();  // made for the previous depth map
    Impl::SceneUpload u;
    u.scene = std::move(scene);
    const SceneTextures& sc = *u.scene;
    if (sc.maxmip && sc.maxmip->mapWidth() == sc.depth.width && sc.maxmip->mapHeight() == sc.depth.height)
        u.pyramid = sc.maxmip;
    // The textures' storage is made at the start of each one's step: on llvmpipe making it costs
    // about what filling it does (the memory is cleared), so each is a paint of its own.
    for (const Image* img : {&sc.depth, &sc.depth, &sc.normals, &sc.color})  // the depth twice: the pyramid
        u.total += 4.0 / 3.0 * double(img->pixels.size()) * sizeof(float);
    d->upload = std::move(u);
}

bool Renderer::sceneUploading() const { return bool(d->upload); }

double Renderer::sceneUploadFraction() const {
    if (!d->upload || d->upload->total <= 0.0) return d->upload ? 0.0 : 1.0;
    return std::clamp(d->upload->done / d->upload->total, 0.0, 1.0);
}

bool Renderer::continueScene(double budgetMs) {
    if (!d->upload) return true;
    Impl::SceneUpload& u = *d->upload;
    const SceneTextures& sc = *u.scene;
    const auto start = Impl::Clock::now();
    const auto deadline = std::isfinite(budgetMs)
                              ? start + std::chrono::duration_cast<Impl::Clock::duration>(
                                            std::chrono::duration<double, std::milli>(std::max(budgetMs, 0.0)))
                              : Impl::Clock::time_point::max();
    auto imageBytes = [](const Image& img) { return double(img.pixels.size()) * sizeof(float); };
    // Steps: 0 depth rows, 1 its mips, 2 the pyramid, 3 its levels, 4 normal rows, 5 their mips,
    // 6 colour rows, 7 their mips, 8 done. At least one piece per call, then until the deadline.
    bool first = true;
    while (u.step < 8 && (first || Impl::Clock::now() < deadline)) {
        // The pieces that cannot be cut (a texture's storage, a mip chain, the pyramid's storage)
        // start a call, never join one: a call lasts the budget or one such piece, not both.
        const Image& stepImage = u.step <= 1 ? sc.depth : u.step <= 3 ? sc.depth : u.step <= 5 ? sc.normals : sc.color;
        const GlTexture& stepTex = u.step <= 1 ? u.depth : u.step <= 5 ? u.normal : u.color;
        const bool whole = u.step == 1 || u.step == 2 || u.step == 5 || u.step == 7 ||
                           ((u.step == 0 || u.step == 4 || u.step == 6) && !stepTex && !stepImage.empty());
        if (whole && !first && std::isfinite(budgetMs)) break;
        first = false;
        switch (u.step) {
        case 0:
        case 4:
        case 6: {
            const Image& img = u.step == 0 ? sc.depth : u.step == 4 ? sc.normals : sc.color;
            GlTexture& tex = u.step == 0 ? u.depth : u.step == 4 ? u.normal : u.color;
            if (img.empty()) {  // no colour map
                u.step += 2;
                break;
            }
            if (!tex) {
                tex = createTexture(*d->context, GL_TEXTURE_2D);
                d->gl().TextureStorage2D(tex.get(), mipLevels(img), u.step == 0 ? GL_R32F : GL_RGBA16F, img.width, img.height);
                break;  // a piece of its own
            }
            const int before = u.row;
            const bool all = d->uploadRows(tex, img, u.row, std::max(deadline, Impl::Clock::now()));
            u.done += imageBytes(img) * (u.row - before) / img.height;
            if (all) {
                u.row = 0;
                ++u.step;
            }
            break;
        }
        case 1:
        case 5:
        case 7: {
            const Image& img = u.step == 1 ? sc.depth : u.step == 5 ? sc.normals : sc.color;
            const GlTexture& tex = u.step == 1 ? u.depth : u.step == 5 ? u.normal : u.color;
            if (mipLevels(img) > 1) d->gl().GenerateTextureMipmap(tex.get());
            u.done += imageBytes(img) / 3.0;
            ++u.step;
            break;
        }
        case 2:
            // The pyramid: built on the CPU (MaxMip.hpp) unless the scene brought it.
            if (!u.pyramid) u.pyramid = std::make_shared<const MaxMipPyramid>(sc.depth);
            u.maxmip = createTexture(*d->context, GL_TEXTURE_2D);
            d->gl().TextureStorage2D(u.maxmip.get(), u.pyramid->levels(), GL_R32F, u.pyramid->levelWidth(0),
                                     u.pyramid->levelHeight(0));
            u.level = u.row = 0;
            ++u.step;
            break;
        case 3: {
            // One GL level per pyramid level, rows bottom first as the pyramid stores them.
            const MaxMipPyramid& py = *u.pyramid;
            const int w = py.levelWidth(u.level), h = py.levelHeight(u.level);
            const int rows = std::min(h - u.row, std::max(1, (1 << 20) / std::max(w, 1)));  // about 4 MB
            d->gl().PixelStorei(GL_UNPACK_ALIGNMENT, 1);
            d->gl().TextureSubImage2D(u.maxmip.get(), u.level, 0, u.row, w, rows, GL_RED, GL_FLOAT,
                                      py.level(u.level).data() + std::size_t(u.row) * std::size_t(w));
            u.done += double(rows) * w * sizeof(float) * (double(sc.depth.pixels.size()) / (double(py.levelWidth(0)) * py.levelHeight(0)));
            u.row += rows;
            if (u.row >= h) {
                u.row = 0;
                if (++u.level >= py.levels()) ++u.step;
            }
            break;
        }
        default:
            break;
        }
    }
    if (u.step < 8) return false;
    d->finishScene(*this);
    return true;
}

void Renderer::Impl::finishScene(Renderer& r) {
    SceneUpload u = std::move(*upload);
    upload.reset();
    const SceneTextures& scene = *u.scene;
    depthTex = std::move(u.depth);
    maxmipTex = std::move(u.maxmip);
    normalTex = std::move(u.normal);
    hasColor = bool(u.color);
    colorTex = std::move(u.color);
    if (u.held) {
        sceneHold = u.scene;
        sceneDepthCopy = Image{};
    } else {
        sceneDepthCopy = scene.depth;  // the caller keeps the scene
        sceneHold.reset();
    }
    r.setConeMap({}, ConeKind::Relaxed);
    r.setConeMap({}, ConeKind::Conservative);
    r.setHorizonMap({});  // made from another depth map
    if (!scene.cone.empty()) r.setConeMap(scene.cone, scene.coneKind);
    sceneW = scene.depth.width;
    sceneH = scene.depth.height;
    if (!modelMesh && planeAspect != r.sceneAspect()) {
        mesh.upload(*context, vao, planeMesh(r.sceneAspect()));
        planeAspect = r.sceneAspect();
        ++contentGeneration;
    }
}

void Renderer::setConeMap(const Image& cone, ConeKind kind) {
    beginConeMap(std::shared_ptr<const Image>(std::shared_ptr<const Image>(), &cone), kind);  // not owned: finished here
    try {
        continueConeMap(kind, std::numeric_limits<double>::infinity());
    } catch (...) {
        d->coneUpload[kind == ConeKind::Relaxed ? 0 : 1].reset();
        throw;
    }
}

void Renderer::beginConeMap(std::shared_ptr<const Image> cone, ConeKind kind) {
    const int k = kind == ConeKind::Relaxed ? 0 : 1;
    d->coneUpload[k].reset();
    if (!cone || cone->empty()) {
        d->coneTex[k].reset();
        return;
    }
    if (cone->channels != 1) throw Error("renderer: the cone map needs 1 channel");
    if (!d->ready) throw Error("renderer used before initialize()");
    const Image& depth = d->sceneDepth();
    if (cone->width != depth.width || cone->height != depth.height)
        throw Error("renderer: the cone map is " + std::to_string(cone->width) + "x" + std::to_string(cone->height) +
                    ", the depth map " + std::to_string(depth.width) + "x" + std::to_string(depth.height));
    d->coneUpload[k] = Impl::ConeUpload{std::move(cone), {}, 0};
}

bool Renderer::continueConeMap(ConeKind kind, double budgetMs) {
    const int k = kind == ConeKind::Relaxed ? 0 : 1;
    if (!d->coneUpload[k]) return true;
    Impl::ConeUpload& u = *d->coneUpload[k];
    const Image& cone = *u.cone;
    const Image& depth = d->sceneDepth();
    const auto start = Impl::Clock::now();
    const double budget = std::isfinite(budgetMs) ? std::max(budgetMs, 0.0) : std::numeric_limits<double>::infinity();
    if (!u.tex) {
        // Its storage first, a piece of its own (on llvmpipe making it costs what filling it does).
        u.tex = createTexture(*d->context, GL_TEXTURE_2D);
        d->gl().TextureStorage2D(u.tex.get(), 1, GL_RG32F, cone.width, cone.height);
        if (Impl::msSince(start) >= budget) return false;
    }
    // Depth and cone ratio side by side: a cone step reads both with one texelFetch (ConeMap.hpp),
    // interleaved 16 rows at a time (GL's row 0 is the image's last).
    const int w = cone.width, h = cone.height;
    std::vector<float> band(std::size_t(w) * 2);
    d->gl().PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    do {
        const int end = std::min(h, u.row + 16);
        for (; u.row < end; ++u.row) {
            const float* dr = depth.pixels.data() + std::size_t(u.row) * std::size_t(w);
            const float* cr = cone.pixels.data() + std::size_t(u.row) * std::size_t(w);
            for (int x = 0; x < w; ++x) {
                band[2 * std::size_t(x)] = dr[x];
                band[2 * std::size_t(x) + 1] = cr[x];
            }
            d->gl().TextureSubImage2D(u.tex.get(), 0, 0, h - 1 - u.row, w, 1, GL_RG, GL_FLOAT, band.data());
        }
    } while (u.row < h && Impl::msSince(start) < budget);
    if (u.row < h) return false;
    d->coneTex[k] = std::move(u.tex);
    d->coneUpload[k].reset();
    return true;
}

}  // namespace relievo::render
