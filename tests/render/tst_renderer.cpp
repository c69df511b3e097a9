// The renderer's plumbing: GL objects owned and deleted in their context, light sets of any
// size, the display read back at the size it was drawn, and GPU timing without stalls.
#include "AnalyticFields.hpp"
#include "RenderFixture.hpp"
#include "core/Limits.hpp"
#include "core/cones/ConeMap.hpp"
#include "core/image/NormalMap.hpp"
#include "core/lighting/LightSet.hpp"
#include "render/GlObjects.hpp"

#include <QtTest>

#include <cmath>

using namespace relievo;
using namespace relievo::testing;

class RendererPlumbing : public QObject {
    Q_OBJECT
    std::unique_ptr<RenderFixture> gl;

private slots:
    void initTestCase() {
        gl = std::make_unique<RenderFixture>();
        gl->setDepth(flatField(32, 0.3), 0.075, false);
    }
    void cleanupTestCase() { gl.reset(); }

    // An owner deletes its name when destroyed with its context current, a moved-from owner
    // deletes nothing, and an owner whose context is not current leaves the name alone.
    void ownersDeleteInTheirContextOnly() {
        render::GlContext context;
        QVERIFY(gladLoadGLContext(&context.gl, reinterpret_cast<GLADloadfunc>(render::HeadlessContext::loader())));
        context.query = &render::HeadlessContext::currentContext;
        context.handle = render::HeadlessContext::currentContext();
        QVERIFY(context.handle != nullptr);
        GLuint name = 0;
        {
            render::GlTexture a = render::createTexture(context, GL_TEXTURE_2D);
            name = a.get();
            QVERIFY(context.gl.IsTexture(name));
            render::GlTexture b = std::move(a);
            QCOMPARE(a.get(), 0u);
            QCOMPARE(b.get(), name);
            QVERIFY(context.gl.IsTexture(name));
        }
        QVERIFY(!context.gl.IsTexture(name));

        render::GlContext elsewhere = context;
        static int otherContext;
        elsewhere.handle = &otherContext;  // as if another context were current
        {
            render::GlBuffer buffer = render::createBuffer(elsewhere);
            name = buffer.get();
            QVERIFY(context.gl.IsBuffer(name));
        }
        QVERIFY(context.gl.IsBuffer(name));
        context.gl.DeleteBuffers(1, &name);
    }

    // A renderer destroyed without release() while its context is current leaves no texture
    // behind.
    void rendererDestructorReleases() {
        const auto& ctx = *gl->renderer().glContext();
        auto liveTextures = [&] {
            int live = 0;
            for (GLuint n = 1; n < 1024; ++n) live += ctx.gl.IsTexture(n) ? 1 : 0;
            return live;
        };
        const int before = liveTextures();
        int during = 0;
        {
            render::Renderer r;
            r.initialize(render::HeadlessContext::loader(), &render::HeadlessContext::currentContext);
            r.setScene({flatField(8, 0.5), Image(8, 8, 3, 0.0f)});
            r.setEnvironmentImage(Image(16, 8, 3, 1.0f));
            render::OffscreenTarget target(r);
            target.resize(8, 8);
            r.render({}, target.framebuffer(), 8, 8);
            during = liveTextures();
        }
        const int after = liveTextures();
        qInfo("live textures: %d before, %d with a second renderer, %d once it is destroyed", before, during, after);
        QVERIFY(during >= before + 8);
        QCOMPARE(after, before);
    }

    // The largest light set a file may hold renders, every light counted: lights straight above
    // a flat Lambertian plane, half the power in the last light. ρ/π · Σ P = 0.8.
    void largestLightSetRenders() {
        const int n = limits::maxLightSetSize;
        LightSet set;
        const glm::dvec3 up = worldToProbe({0.0, 0.0, 1.0}, ProbePlacement::Floor, 0.0);
        for (int i = 0; i < n; ++i) {
            SampledLight l;
            l.direction = up;
            l.power = glm::dvec3(i + 1 < n ? 0.5 * M_PI / (n - 1) : 0.5 * M_PI);
            set.lights.push_back(l);
        }
        gl->renderer().setLightSet(set);
        QCOMPARE(gl->renderer().lightCount(), std::size_t(n));
        render::RenderSettings s;
        s.lighting = LightingMode::LightSet;
        s.shadows = false;
        s.camera.elevation = 70.0;
        const Frame f = gl->render(s, 24, 24);
        int covered = 0;
        for (int y = 0; y < 24; ++y)
            for (int x = 0; x < 24; ++x)
                if (f.radiance.at(x, y, 3) > 0.5f) {
                    ++covered;
                    const double r = f.radiance.at(x, y, 0);
                    QVERIFY2(std::fabs(r - 0.8) < 1e-3, qPrintable(QString("radiance %1, expected 0.8").arg(r)));
                }
        QVERIFY(covered > 100);
        gl->renderer().setLightSet({});
    }

    // A scene and a cone map put in by steps (beginScene / continueScene, beginConeMap /
    // continueConeMap: the studio's way, a band of rows per call with no budget) render the same
    // picture, bit for bit, as setScene and setConeMap; until the last step the previous scene
    // stays, and a new scene drops an unfinished cone upload.
    void stagedUploadsEqualTheOneCallUploads() {
        render::Renderer& r = gl->renderer();
        const int n = 96;
        Image depth(n, n, 1), color(n, n, 4);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                depth.at(x, y) = float(0.5 + 0.4 * std::sin(0.21 * x) * std::cos(0.17 * y + 0.3 * x));
                for (int c = 0; c < 3; ++c) color.at(x, y, c) = float(0.2 + 0.6 * ((x / 8 + y / 8 + c) % 3) / 2.0);
                color.at(x, y, 3) = 1.0f;
            }
        ConeMapOptions co;
        co.kind = ConeKind::Conservative;
        const Image cone = computeConeMap(depth, co);
        render::RenderSettings s;
        s.method = Method::ConeConservative;
        s.camera.elevation = 35.0;
        s.shadows = true;
        gl->setDepth(depth, 0.075, false, color);
        r.setConeMap(cone, ConeKind::Conservative);
        const Frame once = gl->render(s, 64, 64);

        gl->setDepth(Image(48, 32, 1, 0.3f), 0.075, false);  // the previous scene, 48 x 32
        auto scene = std::make_shared<const render::SceneTextures>(depth, computeNormals(depth, 0.075, false), color);
        r.beginScene(scene);
        QVERIFY(r.sceneUploading());
        int calls = 0;
        while (!r.continueScene(0.0)) {
            ++calls;
            QVERIFY(r.sceneUploadFraction() < 1.0);
            QCOMPARE(r.sceneAspect(), 32.0 / 48.0);  // still the previous scene's
        }
        QVERIFY2(calls >= 6, qPrintable(QString("%1 steps").arg(calls)));  // rows in bands, mips, pyramid
        QVERIFY(!r.sceneUploading());
        r.beginConeMap(std::make_shared<const Image>(cone), ConeKind::Conservative);
        QVERIFY(!r.hasConeMap(ConeKind::Conservative));
        int coneCalls = 0;
        while (!r.continueConeMap(ConeKind::Conservative, 0.0)) ++coneCalls;
        QVERIFY(coneCalls >= 3);  // the storage, then 16 rows a call
        QVERIFY(r.hasConeMap(ConeKind::Conservative));
        const Frame staged = gl->render(s, 64, 64);
        QCOMPARE(staged.radiance.pixels.size(), once.radiance.pixels.size());
        int covered = 0;
        for (std::size_t i = 0; i < once.radiance.pixels.size(); ++i) {
            QCOMPARE(staged.radiance.pixels[i], once.radiance.pixels[i]);
            covered += i % 4 == 3 && once.radiance.pixels[i] > 0.5f;
        }
        QVERIFY(covered > 1000);

        // A new scene drops an unfinished cone upload of the old one.
        r.beginConeMap(std::make_shared<const Image>(cone), ConeKind::Relaxed);
        QVERIFY(!r.continueConeMap(ConeKind::Relaxed, 0.0));
        gl->setDepth(flatField(32, 0.3), 0.075, false);
        QVERIFY(r.continueConeMap(ConeKind::Relaxed, 0.0));
        QVERIFY(!r.hasConeMap(ConeKind::Relaxed));
    }

    // readDisplay reads the rectangle drawn last, at its size, whatever the HDR resolution.
    void readDisplayReadsTheDrawnRect() {
        render::OffscreenTarget target(gl->renderer());
        target.resize(100, 80);
        gl->renderer().clearTarget(target.framebuffer(), {1.0f, 0.0f, 0.0f});
        render::RenderSettings s;
        s.background = {0.0f, 0.0f, 1.0f};
        gl->renderer().render(s, target.framebuffer(), render::Renderer::Rect{10, 20, 50, 40}, 0.5);
        const Image img = gl->renderer().readDisplay(target.framebuffer());
        QCOMPARE(img.width, 50);
        QCOMPARE(img.height, 40);
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x)  // red: the cleared target outside the rect
                QVERIFY2(!(img.at(x, y, 0) > 0.9f && img.at(x, y, 1) < 0.1f), "a pixel outside the drawn rect");
    }

    // The interactive form never reads its own frame's timer (it would wait for the GPU); the
    // headless form does.
    void deferredTimingReportsEarlierFrames() {
        render::OffscreenTarget target(gl->renderer());
        target.resize(32, 32);
        render::RenderSettings s;
        const render::FrameStats waited = gl->renderer().render(s, target.framebuffer(), 32, 32);
        QCOMPARE(waited.gpuFramesAgo, 0);
        QVERIFY(waited.gpuMilliseconds > 0.0);
        for (int i = 0; i < 6; ++i) {
            const render::FrameStats st = gl->renderer().render(s, target.framebuffer(), render::Renderer::Rect{0, 0, 32, 32}, 1.0);
            QVERIFY2(st.gpuFramesAgo >= 1, qPrintable(QString("frame %1 reports a time %2 frames ago").arg(i).arg(st.gpuFramesAgo)));
            QVERIFY(st.gpuMilliseconds > 0.0);
        }
    }
};

QTEST_APPLESS_MAIN(RendererPlumbing)
#include "tst_renderer.moc"
