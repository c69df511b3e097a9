// The scene pipeline's keys and builders (core/scene): what each product depends on, and the
// decisions made once for the studio and the CLI (light count clamped to the probe, SH9 of a
// saved light set alone, exported cone maps serving only the kinds they are safe for).
#include "core/Error.hpp"
#include "core/cones/ConeMapFile.hpp"
#include "core/image/ImageIO.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/lighting/Probe.hpp"
#include "core/relief/DemoScene.hpp"
#include "core/scene/Scene.hpp"

#include <QTemporaryDir>
#include <QtTest>

#include <cmath>

using namespace relievo;

namespace {

Image gradientProbe(int w, int h) {
    Image p(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) p.at(x, y, c) = float(0.1 + (x + 2 * y + c) % 7);
    return p;
}

class CountingProgress : public Progress {
public:
    bool cancelAfterFirst = false;
    int reports = 0;
    void report(double) override { ++reports; }
    bool cancelled() const override { return cancelAfterFirst && reports > 0; }
};

}  // namespace

class SceneTest : public QObject {
    Q_OBJECT
    QTemporaryDir tmp;

private slots:
    void keysDependOnWhatTheyShould() {
        Project a;
        Project b = a;
        b.render.camera.azimuth += 10.0;
        b.render.exposure = 2.0f;
        b.render.method = Method::Interval;
        QVERIFY(scene::modelKey(a) == scene::modelKey(b));
        QVERIFY(scene::normalsKey(a) == scene::normalsKey(b));
        QVERIFY(!scene::environmentKey(a) && !scene::environmentKey(b));

        b = a;
        b.render.depthScale = 0.1;
        QVERIFY(scene::modelKey(a) == scene::modelKey(b));
        QVERIFY(!(scene::normalsKey(a) == scene::normalsKey(b)));

        // Supplied normals do not depend on the depth scale.
        Project s = a;
        s.model.demo = false;
        s.model.depthPath = "/d.png";
        s.model.normalsPath = "/n.png";
        Project t = s;
        t.render.depthScale = 0.2;
        t.render.tiling = true;
        QVERIFY(scene::normalsKey(s) == scene::normalsKey(t));

        b = a;
        b.model.invert = true;
        QVERIFY(!(scene::modelKey(a) == scene::modelKey(b)));
    }

    void coneKeysFollowTheShownMethods() {
        Project p;
        p.render.method = Method::Relief;
        QVERIFY(scene::coneKeys(p).empty());
        p.render.method = Method::Cone;
        auto k = scene::coneKeys(p);
        QCOMPARE(int(k.size()), 1);
        QCOMPARE(k[0].kind, ConeKind::Relaxed);
        p.splitView = true;
        p.splitMethod = Method::ConeConservative;
        k = scene::coneKeys(p);
        QCOMPARE(int(k.size()), 2);
        QCOMPARE(k[1].kind, ConeKind::Conservative);
        p.splitView = false;  // the hidden split method needs nothing
        QCOMPARE(int(scene::coneKeys(p).size()), 1);
        Project q = p;
        q.render.tiling = true;
        QVERIFY(!(scene::coneKeys(p)[0] == scene::coneKeys(q)[0]));
    }

    void environmentKeyIgnoresWhatDoesNotChangeIt() {
        Project p;
        p.probe.demoSky = true;
        Project q = p;
        q.probe.markers = true;
        q.probe.previewExposure = 3.0;
        q.render.lighting = LightingMode::SH9;
        q.render.environmentBackground = true;
        QVERIFY(scene::environmentKey(p) == scene::environmentKey(q));
        QVERIFY(!(scene::probePreviewKey(p) == scene::probePreviewKey(q)));
        q = p;
        q.probe.sunElevation = 20.0;
        QVERIFY(!(scene::environmentKey(p) == scene::environmentKey(q)));
        // A saved light set fixes the lights: the count no longer matters.
        p.probe.lightSetPath = "/l.json";
        q = p;
        q.probe.lightCount = 7;
        QVERIFY(scene::environmentKey(p) == scene::environmentKey(q));
        QVERIFY(!scene::environmentUsed(Project{}));
    }

    void lightCountIsClampedToTheProbe() {
        const QString path = tmp.filePath("tiny.exr");
        writeImage(path.toStdString(), gradientProbe(8, 4), {PixelFormat::Float, {}});
        scene::EnvironmentKey k;
        k.probePath = path.toStdString();
        k.lightCount = 128;
        const scene::Environment env = scene::buildEnvironment(k);
        QCOMPARE(env.requestedLights, 128);
        QCOMPARE(env.usedLights, 32);
        QCOMPARE(int(env.lights->lights.size()), 32);
        QVERIFY(!env.warnings.empty());
        // Total power equals the probe's integral whatever the count.
        const glm::dvec3 total = env.lights->totalPower(), integral = probeIntegral(*env.probe);
        for (int c = 0; c < 3; ++c) QVERIFY(std::abs(total[c] - integral[c]) < 1e-9 * integral[c]);
    }

    void savedLightSetAloneHasSH9() {
        LightSet set;
        set.lights.push_back({{0.0, 0.0, 1.0}, {2.0, 1.0, 0.5}});
        const QString path = tmp.filePath("one.json");
        saveLightSetJson(set, path.toStdString());
        scene::EnvironmentKey k;
        k.lightSetPath = path.toStdString();
        const scene::Environment env = scene::buildEnvironment(k);
        QVERIFY(!env.probe);
        QCOMPARE(env.usedLights, 1);
        // One delta light of power P from the zenith: E(n = zenith) = P·max(0, cos 0) per the SH9
        // of a delta (order-2 truncation gives the clamped cosine's first three bands exactly at
        // the light's own direction up to the truncation error, about 5%).
        const glm::dvec3 e = env.sh.irradiance({0.0, 0.0, 1.0});
        QVERIFY(e.x > 1.8 && e.x < 2.2);
        QVERIFY(std::abs(e.y / e.x - 0.5) < 1e-9);
        const glm::dvec3 below = env.sh.irradiance({0.0, 0.0, -1.0});
        QVERIFY(std::abs(below.x) < 0.15 * e.x);
    }

    void environmentBuildIsCancellable() {
        scene::EnvironmentKey k;
        k.demoSky = true;
        k.sunAzimuth = 40, k.sunElevation = 35, k.turbidity = 3;
        k.lightCount = 64;
        CountingProgress p;
        p.cancelAfterFirst = true;
        QVERIFY_THROWS_EXCEPTION(Cancelled, scene::buildEnvironment(k, &p));
    }

    void exportedConeMapServesOnlySafeKinds() {
        const DemoScene demo = makeDemoScene(64);
        const QString depthPath = tmp.filePath("depth.exr");
        writeImage(depthPath.toStdString(), demo.depth, {PixelFormat::Float, {}});
        Project p;
        p.model.demo = false;
        p.model.depthPath = depthPath.toStdString();
        scene::Model model = scene::buildModel(scene::modelKey(p));
        QCOMPARE(model.depthHash, hashDepth(model.depth));
        QVERIFY(model.suppliedNormals.empty());
        const Image normals = scene::buildNormals(model, scene::normalsKey(p));
        QCOMPARE(normals.width, 64);
        QCOMPARE(normals.channels, 3);

        // A relaxed map from a file serves relaxed requests only; conservative ones are computed.
        model.exportedCone = Image(64, 64, 1);
        for (float& v : model.exportedCone.pixels) v = 0.5f;
        model.exportedConeKind = ConeKind::Relaxed;
        ConeCache cache(tmp.filePath("cache").toStdString());
        const scene::ConeProduct relaxed = scene::buildConeMap(model, {scene::modelKey(p), ConeKind::Relaxed, false}, &cache);
        QVERIFY(relaxed.fromExportedFile);
        const scene::ConeProduct conservative =
            scene::buildConeMap(model, {scene::modelKey(p), ConeKind::Conservative, false}, &cache);
        QVERIFY(!conservative.fromExportedFile);
        QVERIFY(!conservative.cacheKey.empty());
        QCOMPARE(conservative.cone.pixels, computeConeMap(model.depth, {ConeKind::Conservative, false}).pixels);
        // A map made for another tiling is refused, naming the file.
        p.model.conePath = "/somewhere/cones.exr";
        model.exportedConeTiling = true;
        QVERIFY_THROWS_EXCEPTION(Error, scene::buildConeMap(model, {scene::modelKey(p), ConeKind::Relaxed, false}, &cache));
    }

    void probePreviewIsBoundedInWidth() {
        scene::EnvironmentKey k;
        k.demoSky = true;
        k.sunAzimuth = 40, k.sunElevation = 35, k.turbidity = 3;
        k.lightCount = 8;
        const scene::Environment env = scene::buildEnvironment(k);
        const Image full = scene::buildProbePreview(env, -4.0, 4096);
        QCOMPARE(full.width, 2 * demoSkyHeight);
        const Image small = scene::buildProbePreview(env, -4.0, 256);
        QCOMPARE(small.width, 256);
        QCOMPARE(small.height, 128);
        // A box filter keeps the mean.
        double a = 0, b = 0;
        for (float v : full.pixels) a += v;
        for (float v : small.pixels) b += v;
        QVERIFY(std::abs(a / full.pixels.size() - b / small.pixels.size()) < 1e-4);
    }
};

QTEST_APPLESS_MAIN(SceneTest)
#include "tst_scene.moc"
