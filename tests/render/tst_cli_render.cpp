// relievo-cli render end to end: the files it writes, read back by channel name.
#include "core/image/ImageIO.hpp"
#include "core/lighting/LightSet.hpp"
#include "core/project/Project.hpp"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QtTest>

#include <algorithm>
#include <cmath>

using namespace relievo;

class CliRender : public QObject {
    Q_OBJECT
    QTemporaryDir dir;

    int run(const QStringList& args, QString* err = nullptr) {
        QProcess p;
        p.start(RELIEVO_CLI, args);
        if (!p.waitForFinished(120000)) return -1;
        if (err) *err = QString::fromLocal8Bit(p.readAllStandardError());
        return p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2;
    }
    QString path(const char* name) { return dir.filePath(name); }

    // Saves `project` as `name` and renders it at 64x48 into `output`.
    int renderProject(const Project& project, const char* name, const char* output, QString* err = nullptr) {
        saveProjectFile(project, path(name).toStdString());
        return run({"render", "--project", path(name), "--size", "64x48", "-o", path(output)}, err);
    }
    Image read(const char* name) { return readImage(path(name).toStdString()); }
    // Values (over all channels) differing by more than `tolerance`.
    static int differing(const Image& a, const Image& b, float tolerance) {
        if (a.pixels.size() != b.pixels.size()) return -1;
        int n = 0;
        for (std::size_t i = 0; i < a.pixels.size(); ++i) n += std::fabs(a.pixels[i] - b.pixels[i]) > tolerance;
        return n;
    }
    // The image corners see no relief at the default camera.
    static std::vector<std::pair<int, int>> corners(const Image& i) {
        return {{0, 0}, {i.width - 1, 0}, {0, i.height - 1}, {i.width - 1, i.height - 1}};
    }

private slots:
    void hitsChannelsOnKnownGeometry() {
        // A flat relief at depth 0.4 seen straight down: every hit is at t = 0.4 below its entry.
        const double d = 0.4;
        Image depth(64, 64, 1, float(d));
        writeImage(path("flat.exr").toStdString(), depth);
        QString err;
        QCOMPARE(run({"render", "--depth", path("flat.exr"), "--camera", "270,90,1.6", "--size", "51x41", "--method",
                      "relief", "-o", path("flat.exr.png"), "--hits", path("hits.exr")},
                     &err),
                 0);
        ImageInfo info;
        Image hits = readImage(path("hits.exr").toStdString(), &info);
        QCOMPARE(hits.width, 51);
        QCOMPARE(hits.height, 41);
        auto channel = [&](const char* name) {
            auto it = std::find(info.channelNames.begin(), info.channelNames.end(), name);
            if (it == info.channelNames.end()) qFatal("channel %s missing", name);
            return int(it - info.channelNames.begin());
        };
        const int eu = channel("entry.u"), ev = channel("entry.v"), su = channel("step.u"), sv = channel("step.v");
        const int hu = channel("hit.u"), hv = channel("hit.v"), hd = channel("hit.depth"), ok = channel("hit.valid");
        // Centre pixel looks at the plane's centre, straight down: no horizontal step.
        QVERIFY(std::fabs(hits.at(25, 20, eu) - 0.5f) < 1e-3);
        QVERIFY(std::fabs(hits.at(25, 20, ev) - 0.5f) < 1e-3);
        QVERIFY(std::fabs(hits.at(25, 20, su)) < 1e-3);
        // Row 0 is the top of the picture: +v is up, +u to the right at EL 90.
        // (rows 10 and 30, columns 15 and 35 all see the plane; the image corners do not.)
        QVERIFY(hits.at(25, 10, ev) > hits.at(25, 30, ev));
        QVERIFY(hits.at(35, 20, eu) > hits.at(15, 20, eu));
        QCOMPARE(hits.at(0, 0, ok), 0.0f);
        QCOMPARE(hits.at(0, 0, eu), 0.0f);
        // Off-centre rays lean outward: the step points away from the centre.
        QVERIFY(hits.at(35, 20, su) > 0.0f && hits.at(15, 20, su) < 0.0f);
        QVERIFY(hits.at(25, 10, sv) > 0.0f && hits.at(25, 30, sv) < 0.0f);
        int checked = 0;
        for (int y = 0; y < hits.height; ++y)
            for (int x = 0; x < hits.width; ++x) {
                if (hits.at(x, y, ok) < 0.5f) continue;
                ++checked;
                QVERIFY(std::fabs(hits.at(x, y, hd) - d) < 2e-3);
                QVERIFY(std::fabs(hits.at(x, y, hu) - (hits.at(x, y, eu) + hits.at(x, y, hd) * hits.at(x, y, su))) < 1e-5);
                QVERIFY(std::fabs(hits.at(x, y, hv) - (hits.at(x, y, ev) + hits.at(x, y, hd) * hits.at(x, y, sv))) < 1e-5);
            }
        QVERIFY(checked > 500);

        // PNG: 8-bit display picture of the requested size.
        ImageInfo pngInfo = probeImage(path("flat.exr.png").toStdString());
        QCOMPARE(pngInfo.width, 51);
        QCOMPARE(pngInfo.bitsPerChannel, 8);
    }

    void exrIsLinearRadianceBeforeToneMapping() {
        // Flat relief, light straight above, no ambient or specular, albedo 0.8 (no colour map):
        // radiance is exactly 0.8 * n.l = 0.8 whatever the exposure, which only changes the PNG.
        Image depth(32, 32, 1, 0.2f);
        writeImage(path("flat2.exr").toStdString(), depth);
        for (const char* ev : {"0", "3"}) {
            QCOMPARE(run({"render", "--depth", path("flat2.exr"), "--camera", "0,90,1.6", "--light", "0,90", "--ambient",
                          "0", "--specular", "0", "--exposure", ev, "--size", "32x32", "-o", path("lin.exr")}),
                     0);
            Image img = readImage(path("lin.exr").toStdString());
            QCOMPARE(img.channels, 4);
            QVERIFY(std::fabs(img.at(16, 16, 0) - 0.8f) < 1e-4);
            QCOMPARE(img.at(16, 16, 3), 1.0f);
        }
    }

    // A packed relief texture (16-bit PNG: RGB = (n+1)/2, A = depth) renders like the depth map
    // it came from: alpha must survive unpremultiplied through writing and reading.
    void packedReliefRendersLikeItsDepthMap() {
        QCOMPARE(run({"demo", "-o", path("demo2")}), 0);
        const QString depth = path("demo2/demo_depth.png"), color = path("demo2/demo_color.png");
        QCOMPARE(run({"relief", "--depth", depth, "-o", path("packed.png")}), 0);
        const QStringList common = {"--color", color, "--size", "160x120", "--camera", "30,50,1.4"};
        QCOMPARE(run(QStringList{"render", "--depth", depth, "-o", path("from_depth.png")} + common), 0);
        QCOMPARE(run(QStringList{"render", "--relief", path("packed.png"), "-o", path("from_relief.png")} + common), 0);
        Image a = readImage(path("from_depth.png").toStdString()), b = readImage(path("from_relief.png").toStdString());
        int off = 0;
        for (std::size_t i = 0; i < a.pixels.size(); ++i) off += std::fabs(a.pixels[i] - b.pixels[i]) > 1.5f / 255.0f;
        QVERIFY2(off <= int(a.pixels.size() / 1000), qPrintable(QString("%1 values differ").arg(off)));
    }

    // relievo-cli conemap writes the documented EXR; render --cone takes it, refuses a map of
    // the wrong kind or of another depth map, and warns when a map is merely slow.
    void coneMapCommandAndRenderWithIt() {
        QCOMPARE(run({"demo", "-o", path("demo3")}), 0);
        const QString depth = path("demo3/demo_depth.png");
        QString err;
        QCOMPARE(run({"conemap", "--depth", depth, "-o", path("relaxed.exr")}, &err), 0);
        QCOMPARE(run({"conemap", "--depth", depth, "--kind", "conservative", "-o", path("conservative.exr")}), 0);
        ImageInfo info;
        readImage(path("relaxed.exr").toStdString(), &info);
        for (const char* c : {"normal.x", "normal.y", "cone", "depth"})
            QVERIFY2(std::find(info.channelNames.begin(), info.channelNames.end(), c) != info.channelNames.end(), c);
        QCOMPARE(QString::fromStdString(info.attributes["relievo:cone_kind"]), QString("relaxed"));
        QCOMPARE(QString::fromStdString(info.attributes["relievo:tiling"]), QString("0"));
        QCOMPARE(info.attributes["relievo:source_hash"].size(), std::size_t(16));

        const QStringList size = {"--size", "64x48"};
        QCOMPARE(run(QStringList{"render", "--method", "cone", "--cone", path("relaxed.exr"), "-o", path("c1.png")} + size, &err), 0);
        QVERIFY(QFile::exists(path("c1.png")));
        // With --depth too: the hash must match.
        QCOMPARE(run(QStringList{"render", "--depth", depth, "--method", "cone", "--cone", path("relaxed.exr"), "-o", path("c2.png")} + size), 0);
        Image other(96, 96, 1, 0.3f);
        writeImage(path("other.exr").toStdString(), other);
        QVERIFY(run(QStringList{"render", "--depth", path("other.exr"), "--method", "cone", "--cone", path("relaxed.exr"), "-o", path("c3.png")} + size, &err) != 0);
        QVERIFY2(err.contains("source hash"), qPrintable(err));
        QVERIFY(!QFile::exists(path("c3.png")));
        // A relaxed map is unsafe for cone-conservative: refused.
        QVERIFY(run(QStringList{"render", "--method", "cone-conservative", "--cone", path("relaxed.exr"), "-o", path("c4.png")} + size, &err) != 0);
        QVERIFY2(err.contains("unsafe"), qPrintable(err));
        QVERIFY(!QFile::exists(path("c4.png")));
        // A conservative map for cone: correct but slower, a warning.
        QCOMPARE(run(QStringList{"render", "--method", "cone", "--cone", path("conservative.exr"), "-o", path("c5.png")} + size, &err), 0);
        QVERIFY2(err.contains("warning") && err.contains("slower"), qPrintable(err));
        // 8-bit export: sqrt(cone) rounded down.
        QCOMPARE(run({"conemap", "--depth", depth, "-o", path("cone8.png")}), 0);
        Image packed = readImage(path("cone8.png").toStdString()), full = readImage(path("relaxed.exr").toStdString(), &info);
        const int cc = int(std::find(info.channelNames.begin(), info.channelNames.end(), "cone") - info.channelNames.begin());
        for (int y = 0; y < packed.height; y += 5)
            for (int x = 0; x < packed.width; x += 5) {
                const double s = packed.at(x, y, 2);
                QVERIFY(s * s <= full.at(x, y, cc) + 1e-6);
            }
    }

    // relievo-cli probe sky and lights: n lights in the documented JSON and EXR, powers summing to
    // the probe's integral, an overlay of the probe's size; bad probes refused.
    void lightsCommand() {
        QCOMPARE(run({"probe", "sky", "--sun", "60,25", "--size", "256x128", "-o", path("sky.exr")}), 0);
        QString err;
        QCOMPARE(run({"lights", "--probe", path("sky.exr"), "--count", "37", "-o", path("l.json"), "--exr", path("l.exr"), "--overlay", path("ov.png")}, &err), 0);
        QFile f(path("l.json"));
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QJsonObject doc = QJsonDocument::fromJson(f.readAll()).object();
        QCOMPARE(doc["format"].toInt(), 1);
        QCOMPARE(doc["sampler"].toString(), QString("median-cut"));
        const QJsonArray lights = doc["lights"].toArray();
        QCOMPARE(lights.size(), 37);
        double total = 0;
        for (const auto& l : lights) {
            const QJsonArray d = l.toObject()["direction"].toArray();
            QVERIFY(std::fabs(std::hypot(d[0].toDouble(), d[1].toDouble(), d[2].toDouble()) - 1.0) < 1e-12);
            total += l.toObject()["power"].toArray()[1].toDouble();
        }
        Image sky = readImage(path("sky.exr").toStdString());
        double integral = 0;
        for (int y = 0; y < sky.height; ++y)
            for (int x = 0; x < sky.width; ++x)
                integral += double(sky.at(x, y, 1)) * (2 * M_PI / sky.width) * (M_PI / sky.height) * std::sin(M_PI * (y + 0.5) / sky.height);
        QVERIFY(std::fabs(total / integral - 1.0) < 1e-6);
        QCOMPARE(probeImage(path("l.exr").toStdString()).width, 37);
        QCOMPARE(probeImage(path("ov.png").toStdString()).width, 256);
        writeImage(path("square.exr").toStdString(), Image(64, 64, 3, 1.0f));
        QVERIFY(run({"lights", "--probe", path("square.exr"), "-o", path("bad.json")}, &err) != 0);
        QVERIFY2(err.contains("twice as wide") && err.contains("square.exr"), qPrintable(err));
        QVERIFY(!QFile::exists(path("bad.json")));
        // The probe as background: a uniform probe of radiance 0.25 shows as sRGB(0.25) where no
        // relief is (the image corners).
        writeImage(path("grey.exr").toStdString(), Image(64, 32, 3, 0.25f));
        QCOMPARE(run({"render", "--demo", "--probe", path("grey.exr"), "--lights", "8", "--probe-background", "--size", "64x48", "-o", path("bg.png")}), 0);
        const Image bg = readImage(path("bg.png").toStdString());
        QVERIFY(std::fabs(bg.at(0, 0, 0) - 137.0f / 255.0f) <= 2.0f / 255.0f);  // sRGB(0.25) = 137
        QVERIFY(std::fabs(bg.at(63, 47, 2) - 137.0f / 255.0f) <= 2.0f / 255.0f);
        // Rendering with the set and with SH9 works headless.
        QCOMPARE(run({"render", "--demo", "--light-set", path("l.json"), "--size", "64x48", "-o", path("lit.png")}), 0);
        QCOMPARE(run({"render", "--demo", "--probe", path("sky.exr"), "--sh9", "--size", "64x48", "-o", path("sh.png")}), 0);
    }

    // A project in SH9 mode whose only environment source is a saved light set: lit by the SH9
    // of the light set, as in the studio (it used to fail with "--sh9: needs --probe or --sky").
    void projectSh9OfLightSetAlone() {
        LightSet set;
        set.lights.push_back({glm::dvec3(0.0, 0.6, 0.8), glm::dvec3(3.0, 1.0, 0.25)});
        set.lights.push_back({glm::dvec3(-0.8, 0.0, 0.6), glm::dvec3(0.2, 0.5, 2.0)});
        saveLightSetJson(set, path("two.json").toStdString());
        Project p;  // the demo wall
        p.probe.lightSetPath = path("two.json").toStdString();
        p.render.lighting = LightingMode::SH9;
        QString err;
        QCOMPARE(renderProject(p, "sh9.relievo", "sh9.png", &err), 0);
        p.render.lighting = LightingMode::PointLight;
        QCOMPARE(renderProject(p, "point.relievo", "point.png"), 0);
        const Image sh = read("sh9.png"), point = read("point.png");
        const int off = differing(sh, point, 4.0f / 255.0f);
        QVERIFY2(off > int(sh.pixels.size() / 10), qPrintable(QString("only %1 values differ").arg(off)));
        // The same from the command line; with no source at all --sh9 is still refused.
        QCOMPARE(run({"render", "--demo", "--light-set", path("two.json"), "--sh9", "--size", "64x48", "-o", path("sh9b.png")}, &err), 0);
        QCOMPARE(differing(read("sh9b.png"), sh, 1.0f / 255.0f), 0);
        QCOMPARE(run({"render", "--demo", "--sh9", "--size", "64x48", "-o", path("sh9c.png")}, &err), 1);
        QVERIFY2(err.contains("--sh9: needs --probe, --sky or --light-set"), qPrintable(err));
        QVERIFY(!QFile::exists(path("sh9c.png")));
    }

    // A point-lit project with the demo sky and the probe background on draws the sky where no
    // relief is, as the studio does (it used to draw the plain background).
    void projectPointLightWithSkyBackground() {
        Project p;
        p.probe.demoSky = true;
        p.render.lighting = LightingMode::PointLight;
        p.render.environmentBackground = true;
        QCOMPARE(renderProject(p, "point-sky.relievo", "point-sky.png"), 0);
        p.render.environmentBackground = false;
        QCOMPARE(renderProject(p, "point-plain.relievo", "point-plain.png"), 0);
        p.render.environmentBackground = true;
        p.render.lighting = LightingMode::LightSet;  // the background does not depend on the lighting
        QCOMPARE(renderProject(p, "lights-sky.relievo", "lights-sky.png"), 0);
        const Image sky = read("point-sky.png"), plain = read("point-plain.png"), reference = read("lights-sky.png");
        for (auto [x, y] : corners(sky)) {
            float change = 0.0f;
            for (int c = 0; c < 3; ++c) {
                change = std::max(change, std::fabs(sky.at(x, y, c) - plain.at(x, y, c)));
                QVERIFY2(std::fabs(sky.at(x, y, c) - reference.at(x, y, c)) <= 1.0f / 255.0f, qPrintable(QString("(%1, %2)").arg(x).arg(y)));
            }
            QVERIFY2(change > 10.0f / 255.0f, qPrintable(QString("(%1, %2) shows the plain background").arg(x).arg(y)));
        }
        // With a uniform probe the sky's colour is known: radiance 0.25 shows as sRGB(0.25) = 137.
        writeImage(path("grey-point.exr").toStdString(), Image(64, 32, 3, 0.25f));
        p.probe.demoSky = false;
        p.probe.probePath = path("grey-point.exr").toStdString();
        p.render.lighting = LightingMode::PointLight;
        QCOMPARE(renderProject(p, "point-grey.relievo", "point-grey.png"), 0);
        const Image grey = read("point-grey.png");
        for (auto [x, y] : corners(grey))
            for (int c = 0; c < 3; ++c) QVERIFY(std::fabs(grey.at(x, y, c) - 137.0f / 255.0f) <= 2.0f / 255.0f);
    }

    // 128 lights asked of a 4x2 probe: the environment builder clamps the count to the probe's
    // 8 pixels (with a warning), so the frame equals the one with 8 lights.
    void projectLightCountClampedToProbePixels() {
        Image tiny(4, 2, 3);
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 4; ++x)
                for (int c = 0; c < 3; ++c) tiny.at(x, y, c) = 0.2f + 0.3f * float(x) + (y == 0 ? 1.0f : 0.0f) + 0.1f * float(c);
        writeImage(path("tiny.exr").toStdString(), tiny);
        Project p;
        p.probe.probePath = path("tiny.exr").toStdString();
        p.probe.lightCount = 128;
        p.render.lighting = LightingMode::LightSet;
        QString err;
        QCOMPARE(renderProject(p, "tiny128.relievo", "tiny128.png", &err), 0);
        QVERIFY2(err.contains("8 lights instead of 128"), qPrintable(err));
        p.probe.lightCount = 8;
        QCOMPARE(renderProject(p, "tiny8.relievo", "tiny8.png", &err), 0);
        QVERIFY2(!err.contains("warning"), qPrintable(err));
        QCOMPARE(differing(read("tiny128.png"), read("tiny8.png"), 0.5f / 255.0f), 0);
        p.probe.lightCount = 4;  // a control: fewer lights light it differently
        QCOMPARE(renderProject(p, "tiny4.relievo", "tiny4.png"), 0);
        QVERIFY(differing(read("tiny4.png"), read("tiny8.png"), 0.5f / 255.0f) > 0);
    }

    void demoAndNormalsCommands() {
        QCOMPARE(run({"demo", "-o", path("demo")}), 0);
        ImageInfo info = probeImage(path("demo/demo_depth.png").toStdString());
        QCOMPARE(info.bitsPerChannel, 16);
        QCOMPARE(run({"normals", "--depth", path("demo/demo_depth.png"), "-o", path("n.png")}), 0);
        ImageInfo n = probeImage(path("n.png").toStdString());
        QCOMPARE(n.channels, 3);
        QCOMPARE(n.bitsPerChannel, 16);
        QCOMPARE(run({"normals", "--depth", path("demo/demo_depth.png"), "-o", path("n.exr")}), 0);
        Image ne = readImage(path("n.exr").toStdString());
        for (int i = 0; i < 100; ++i) {
            const int x = (i * 37) % ne.width, y = (i * 91) % ne.height;
            const double len = std::sqrt(ne.at(x, y, 0) * ne.at(x, y, 0) + ne.at(x, y, 1) * ne.at(x, y, 1) + ne.at(x, y, 2) * ne.at(x, y, 2));
            QVERIFY(std::fabs(len - 1.0) < 1e-4);
        }
    }
};

QTEST_APPLESS_MAIN(CliRender)
#include "tst_cli_render.moc"
