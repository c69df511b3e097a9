// relievo-cli probe merge | convert | align | blend (issue 12): each step from files, its
// output checked against what core computes from the same inputs, and bad inputs refused with
// a message naming the file and nothing written.
#include "CliRun.hpp"

#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"
#include "core/lighting/Probe.hpp"
#include "core/probe/Panorama.hpp"
#include "core/probe/ProbeBuild.hpp"
#include "core/project/Project.hpp"

#include <QTemporaryDir>
#include <QtTest>

#include <cmath>

using namespace relievo;
using namespace relievo::testing;

namespace {

// A smooth lat-long environment with some structure (values 0.05 … ~2).
Image environment(int w, int h) {
    Image e(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 d = probeDirection(x + 0.5, y + 0.5, w, h);
            e.at(x, y, 0) = float(0.6 + 0.5 * d.x + 0.3 * std::sin(3 * d.y));
            e.at(x, y, 1) = float(0.6 + 0.5 * d.y + 0.3 * std::cos(2 * d.z));
            e.at(x, y, 2) = float(0.6 + 0.5 * d.z + 0.2 * d.x * d.y);
        }
    return e;
}

double maxDifference(const Image& a, const Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) m = std::max(m, double(std::abs(a.pixels[i] - b.pixels[i])));
    return m;
}

}  // namespace

class CliProbe : public QObject {
    Q_OBJECT
    QTemporaryDir m_tmp;

    QString freshDir(const QString& name) {
        const QString dir = m_tmp.filePath(name);
        if (!QDir().mkpath(dir)) qFatal("cannot create %s", qPrintable(dir));
        return dir;
    }
    std::string in(const QString& dir, const char* name) { return (dir + "/" + name).toStdString(); }

private slots:
    // A linear bracket (float TIFF, times given) merges to the radiance; the clip mask marks
    // the pixels saturated in every exposure.
    void mergeLinearBracket() {
        const QString dir = freshDir("merge");
        Image radiance(32, 16, 3);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 32; ++x)
                for (int c = 0; c < 3; ++c) radiance.at(x, y, c) = float(0.05 * std::pow(1.12, x) * (1 + 0.1 * c));
        radiance.at(0, 0, 0) = radiance.at(0, 0, 1) = radiance.at(0, 0, 2) = 1000.0f;  // a sun, clipped everywhere
        const double times[] = {0.25, 1.0, 4.0};
        QStringList files;
        for (int j = 0; j < 3; ++j) {
            Image e = radiance;
            for (float& v : e.pixels) v = std::min(1.0f, float(v * times[j]));
            const QString name = QString("e%1.exr").arg(j);
            writeImage(in(dir, qPrintable(name)), e, {PixelFormat::Float, {"R", "G", "B"}});
            files << name;
        }
        checkSuccess(runCli(QStringList{"probe", "merge"} + files + QStringList{"--times", "0.25", "1", "4", "-o", "hdr.exr",
                                                                              "--clip-mask", "clip.png"},
                            dir));
        const Image hdr = readImage(in(dir, "hdr.exr"));
        const Image clip = readImage(in(dir, "clip.png"));
        double worst = 0;
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 32; ++x) {
                if (x == 0 && y == 0) continue;
                for (int c = 0; c < 3; ++c)
                    worst = std::max(worst, std::abs(double(hdr.at(x, y, c)) / radiance.at(x, y, c) - 1.0));
                QCOMPARE(clip.at(x, y, 0), 0.0f);
            }
        QVERIFY2(worst < 1e-4, qPrintable(QString::number(worst)));
        QCOMPARE(clip.at(0, 0, 0), 1.0f);
        QCOMPARE(hdr.at(0, 0, 0), 4.0f);  // the shortest exposure's value: 1 / 0.25
    }

    // convert writes what core's convertPanorama computes; align with two exact pairs turns B
    // back; blend with a mask file is A·C + B·(1 − C).
    void convertAlignBlend() {
        const QString dir = freshDir("views");
        const Image env = environment(128, 64);
        writeImage(in(dir, "env.exr"), env, {PixelFormat::Float, {"R", "G", "B"}});
        checkSuccess(runCli({"probe", "convert", "env.exr", "--from", "latlong", "--to", "ball", "--size", "200x200", "-o", "ball.exr"}, dir));
        PanoramaOptions o;
        o.width = o.height = 200;
        QVERIFY(maxDifference(readImage(in(dir, "ball.exr")), convertPanorama(env, PanoramaFormat::LatLong, PanoramaFormat::Ball, o)) < 1e-6);
        checkSuccess(runCli({"probe", "convert", "ball.exr", "--from", "ball", "--to", "latlong", "--fit-circle", "--size", "128x64",
                             "-o", "back.exr"},
                            dir));
        // B: the environment turned 90° about z (yaw); two pairs of the same features.
        checkSuccess(runCli({"probe", "convert", "env.exr", "--from", "latlong", "--to", "latlong", "--rotate", "90,0,0", "-o", "b.exr"}, dir));
        const Image b = readImage(in(dir, "b.exr"));
        QVERIFY(maxDifference(b, env) > 0.1);
        // A feature at direction d in A is at R_z(90°)·d in B.
        auto pixelOf = [](const glm::dvec3& d) { return *panoramaCoordinate(PanoramaFormat::LatLong, d, 128, 64); };
        const glm::dvec3 d1 = glm::normalize(glm::dvec3(-1, 0.2, 0.3)), d2 = glm::normalize(glm::dvec3(0.1, 1, -0.4));
        auto turned = [](const glm::dvec3& d) { return glm::dvec3(-d.y, d.x, d.z); };
        const glm::dvec2 a1 = pixelOf(d1), b1 = pixelOf(turned(d1)), a2 = pixelOf(d2), b2 = pixelOf(turned(d2));
        const QString points = QString("%1,%2,%3,%4;%5,%6,%7,%8").arg(a1.x).arg(a1.y).arg(b1.x).arg(b1.y).arg(a2.x).arg(a2.y).arg(b2.x).arg(b2.y);
        const CliRun r = runCli({"probe", "align", "env.exr", "b.exr", "--points", points, "-o", "b_aligned.exr"}, dir);
        checkSuccess(r);
        QVERIFY2(r.out.contains("rotation B → A: 90.0"), qPrintable(r.out));
        const Image aligned = readImage(in(dir, "b_aligned.exr"));
        double se = 0;
        for (std::size_t i = 0; i < env.pixels.size(); ++i) se += std::pow(aligned.pixels[i] - env.pixels[i], 2.0);
        const double psnr = 10 * std::log10(4.0 / (se / double(env.pixels.size())));
        qInfo("B turned back onto A: %.1f dB (peak 2)", psnr);
        QVERIFY(psnr > 40.0);
        // Blend: C = 1 on the left half, 0 on the right.
        Image mask(128, 64, 1);
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) mask.at(x, y) = 1.0f;
        writeImage(in(dir, "mask.png"), mask, {PixelFormat::UInt8, {}});
        checkSuccess(runCli({"probe", "blend", "env.exr", "b.exr", "--mask", "mask.png", "-o", "blend.exr"}, dir));
        const Image blend = readImage(in(dir, "blend.exr"));
        QCOMPARE(blend.at(10, 20, 1), env.at(10, 20, 1));
        QCOMPARE(blend.at(100, 20, 1), b.at(100, 20, 1));
        checkSuccess(runCli({"probe", "blend", "env.exr", "b_aligned.exr", "--auto-mask", "90", "--save-mask", "auto.png", "-o", "blend2.exr"}, dir));
    }

    // `probe build --project` runs the project's build (as the probe editor does) and writes
    // what buildProbe computes; a project without a build is refused.
    void buildFromProject() {
        const QString dir = freshDir("build");
        const Image env = environment(128, 64);
        const Image ball = renderMirrorBall(env, 160);
        Project project;
        for (int j = 0; j < 3; ++j) {
            const double t = std::pow(4.0, j - 1);
            Image e = ball;
            for (float& v : e.pixels) v = std::min(1.0f, float(v * t));
            const std::string path = in(dir, qPrintable(QString("e%1.exr").arg(j)));
            writeImage(path, e, {PixelFormat::Float, {"R", "G", "B"}});
            project.probe.build.views[0].exposures.push_back(path);
            project.probe.build.views[0].times.push_back(t);
        }
        project.probe.build.width = 128;
        project.probe.build.output = in(dir, "probe.exr");
        saveProjectFile(project, in(dir, "p.relievo"));
        checkSuccess(runCli({"probe", "build", "--project", "p.relievo"}, dir));
        const Image written = readImage(in(dir, "probe.exr"));
        const Image expected = buildProbe(loadProjectFile(in(dir, "p.relievo")).probe.build).probe;
        QVERIFY(maxDifference(written, expected) < 1e-6);
        saveProjectFile(Project{}, in(dir, "empty.relievo"));
        const QStringList keep = QDir(dir).entryList(QDir::Files);
        checkRefusal(runCli({"probe", "build", "--project", "empty.relievo", "-o", "x.exr"}, dir), dir, "no probe build", keep);
    }

    void badInputs() {
        const QString dir = freshDir("bad");
        writeImage(in(dir, "env.exr"), environment(64, 32), {PixelFormat::Float, {"R", "G", "B"}});
        writeImage(in(dir, "small.exr"), environment(32, 16), {PixelFormat::Float, {"R", "G", "B"}});
        writeImage(in(dir, "square.exr"), Image(40, 40, 3, 0.5f), {PixelFormat::Float, {"R", "G", "B"}});
        writeImage(in(dir, "e1.png"), Image(16, 16, 3, 0.5f), {PixelFormat::UInt8, {}});
        writeImage(in(dir, "e2.png"), Image(16, 16, 3, 0.6f), {PixelFormat::UInt8, {}});
        writeImage(in(dir, "big.png"), Image(20, 16, 3, 0.6f), {PixelFormat::UInt8, {}});
        const QStringList keep = QDir(dir).entryList(QDir::Files);
        // merge
        checkRefusal(runCli({"probe", "merge", "e1.png", "e2.png", "-o", "h.exr"}, dir), dir, "e1.png", keep);  // no EXIF, no times
        checkRefusal(runCli({"probe", "merge", "e1.png", "e2.png", "--times", "1", "1", "-o", "h.exr"}, dir), dir, "identical|same", keep);
        checkRefusal(runCli({"probe", "merge", "e1.png", "big.png", "--times", "1", "2", "-o", "h.exr"}, dir), dir, "big.png", keep);
        checkRefusal(runCli({"probe", "merge", "e1.png", "missing.png", "--times", "1", "2", "-o", "h.exr"}, dir), dir, "missing.png", keep);
        checkRefusal(runCli({"probe", "merge", "e1.png", "e2.png", "--times", "1", "-o", "h.exr"}, dir), dir, "--times", keep);
        checkRefusal(runCli({"probe", "merge", "e1.png", "-o", "h.exr"}, dir), dir, "images|2", keep);
        checkRefusal(runCli({"probe", "merge", "e1.png", "e2.png", "--times", "1", "2", "--response", "nocurve.json", "-o", "h.exr"}, dir),
                     dir, "nocurve.json", keep);
        // convert
        checkRefusal(runCli({"probe", "convert", "square.exr", "--from", "latlong", "--to", "ball", "-o", "o.exr"}, dir), dir, "square.exr", keep);
        checkRefusal(runCli({"probe", "convert", "env.exr", "--from", "globe", "--to", "ball", "-o", "o.exr"}, dir), dir, "globe", keep);
        checkRefusal(runCli({"probe", "convert", "env.exr", "--from", "latlong", "--to", "ball", "--circle", "1,1,5", "-o", "o.exr"}, dir),
                     dir, "--circle", keep);
        checkRefusal(runCli({"probe", "convert", "nothere.exr", "--from", "ball", "--to", "latlong", "-o", "o.exr"}, dir), dir, "nothere.exr", keep);
        checkRefusal(runCli({"probe", "convert", "env.exr", "--from", "latlong", "--to", "ball", "-o", "o.png"}, dir), dir, "o.png", keep);
        // align
        checkRefusal(runCli({"probe", "align", "env.exr", "small.exr", "--auto", "-o", "o.exr"}, dir), dir, "small.exr", keep);
        checkRefusal(runCli({"probe", "align", "env.exr", "env.exr", "--points", "1,1,1,1", "-o", "o.exr"}, dir), dir, "pair", keep);
        checkRefusal(runCli({"probe", "align", "env.exr", "env.exr", "-o", "o.exr"}, dir), dir, "--points", keep);
        // blend
        checkRefusal(runCli({"probe", "blend", "env.exr", "small.exr", "--auto-mask", "90", "-o", "o.exr"}, dir), dir, "small.exr", keep);
        checkRefusal(runCli({"probe", "blend", "env.exr", "env.exr", "--mask", "e1.png", "-o", "o.exr"}, dir), dir, "e1.png", keep);
    }
};

QTEST_GUILESS_MAIN(CliProbe)
#include "tst_cli_probe.moc"
