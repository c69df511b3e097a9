// Every method through the real GL path (OSMesa), measured against the exact first intersection
// with the bilinear height field, and against the CPU version of the same method.
#include "AnalyticFields.hpp"
#include "RenderFixture.hpp"
#include "core/cones/ConeMap.hpp"
#include "core/relief/HitAccuracy.hpp"
#include "core/relief/ReliefSearch.hpp"

#include <QtTest>

#include <cmath>
#include <map>

using namespace relievo;
using namespace relievo::testing;

namespace {

constexpr int kField = 512;   // large enough that one linear step spans several texels at EL 45
constexpr int kView = 200;

render::RenderSettings settingsAt(Method m, double elevation) {
    render::RenderSettings s;
    s.method = m;
    s.camera.elevation = elevation;
    s.camera.azimuth = 30.0;
    s.camera.distance = 1.6;
    s.shadows = false;
    // The exact intersection and the CPU twins are level 0's, with fixed step counts:
    // tst_filtering covers the footprint's level of detail and the adaptive counts.
    s.filtering = false;
    s.adaptiveSteps = false;
    return s;
}

Image fieldByName(const QString& name) {
    if (name == "step") return stepField(kField);
    if (name == "pyramid") return pyramidField(kField);
    if (name == "dimple") return dimpleField(kField);
    return spikeField(kField);
}

// Fraction of covered pixels whose method hit lies within one texel of `reference` hits that a
// CPU search computes for the very same rays.
double agreementWithCpu(const HitAccuracy& acc, const ReliefSearch& cpu, Method m, const StepCounts& steps,
                        const HeightField& field, double depthScale) {
    std::size_t agree = 0;
    for (const PixelHit& p : acc.pixels) {
        // Recover the normalised view direction from the uv step (plane units, aspect 1 here).
        const double sx = p.ray.du / depthScale, sy = p.ray.dv * field.aspect() / depthScale;
        const double vz = -1.0 / std::sqrt(1.0 + sx * sx + sy * sy);
        ViewRay vr{p.ray, vz, sx * -vz, sy * -vz};
        SearchResult r = cpu.run(m, vr, steps);
        const double e = std::max(std::fabs(r.u - p.u) * field.width(), std::fabs(r.v - p.v) * field.height());
        if (e <= 1.0) ++agree;
    }
    return acc.pixels.empty() ? 0.0 : double(agree) / acc.pixels.size();
}

}  // namespace

class ReliefAccuracy : public QObject {
    Q_OBJECT
    std::unique_ptr<RenderFixture> gl;

    // Cone maps per field and kind, computed once.
    std::map<std::pair<const float*, int>, Image> cones;
    const Image& conesFor(const Image& depth, Method m, bool tiling) {
        const int kind = methodNeedsRelaxedCones(m) ? 0 : 1;
        auto key = std::make_pair(depth.pixels.data(), kind * 2 + tiling);
        auto it = cones.find(key);
        if (it == cones.end()) {
            ConeMapOptions o;
            o.kind = kind == 0 ? ConeKind::Relaxed : ConeKind::Conservative;
            o.tiling = tiling;
            it = cones.emplace(key, computeConeMap(depth, o)).first;
        }
        return it->second;
    }

    HitAccuracy run(const Image& depth, const render::RenderSettings& s) {
        gl->setDepth(depth, s.depthScale, s.tiling, {}, methodUsesConeMap(s.method) ? conesFor(depth, s.method, s.tiling) : Image{},
                     methodNeedsRelaxedCones(s.method) ? ConeKind::Relaxed : ConeKind::Conservative);
        Frame f = gl->render(s, kView, kView);
        return measureHits(f.rays, f.hits, HeightField(depth, s.tiling));
    }

private slots:
    void initTestCase() { gl = std::make_unique<RenderFixture>(); }
    void cleanupTestCase() { gl.reset(); }

    // Acceptance: relief and interval within one texel on >= 99% of covered pixels at
    // EL >= 45 with default steps, on the smooth fields.
    void smoothFieldsMatchExact_data() {
        QTest::addColumn<QString>("field");
        QTest::addColumn<double>("elevation");
        for (const char* f : {"step", "pyramid", "dimple"})
            for (double el : {90.0, 45.0}) QTest::addRow("%s EL%g", f, el) << QString(f) << el;
    }
    void smoothFieldsMatchExact() {
        QFETCH(QString, field);
        QFETCH(double, elevation);
        const Image depth = fieldByName(field);
        for (Method m : {Method::Relief, Method::Interval}) {
            HitAccuracy acc = run(depth, settingsAt(m, elevation));
            QVERIFY2(acc.pixels.size() > 10000, "the plane must cover most of the view");
            qInfo("%s %s EL%g: %.2f%% within one texel, mean %.3f, max %.2f texels", qPrintable(field),
                  methodName(m).data(), elevation, 100 * acc.fractionWithinOneTexel, acc.meanErrorTexels,
                  acc.maxErrorTexels);
            QVERIFY2(acc.fractionWithinOneTexel >= 0.99, qPrintable(QString("%1 on %2 at EL %3: %4% within one texel")
                                                                        .arg(methodName(m).data())
                                                                        .arg(field)
                                                                        .arg(elevation)
                                                                        .arg(100 * acc.fractionWithinOneTexel)));
        }
    }

    // Issue acceptance: the cone method matches the exact intersection within one texel on
    // >= 99.5% of covered pixels at EL 45 and >= 99% at EL 15, default steps, smooth fields.
    void coneMethodsMatchExact_data() {
        QTest::addColumn<QString>("field");
        QTest::addColumn<double>("elevation");
        QTest::addColumn<int>("method");
        for (const char* f : {"step", "pyramid", "dimple"})
            for (double el : {90.0, 45.0, 15.0})
                for (Method m : {Method::Cone, Method::ConeSecant, Method::ConeConservative})
                    QTest::addRow("%s EL%g %s", f, el, methodName(m).data()) << QString(f) << el << int(m);
    }
    void coneMethodsMatchExact() {
        QFETCH(QString, field);
        QFETCH(double, elevation);
        QFETCH(int, method);
        static std::map<QString, Image> fields;
        if (!fields.count(field)) fields[field] = fieldByName(field);
        const Image& depth = fields[field];
        HitAccuracy acc = run(depth, settingsAt(Method(method), elevation));
        qInfo("%s %s EL%g: %.2f%% within one texel, mean %.3f texels", qPrintable(field), methodName(Method(method)).data(),
              elevation, 100 * acc.fractionWithinOneTexel, acc.meanErrorTexels);
        QVERIFY(acc.pixels.size() > 5000);
        if (Method(method) != Method::ConeSecant) {
            QVERIFY(acc.fractionWithinOneTexel >= (elevation >= 45.0 ? 0.995 : 0.99));
        } else {
            // Two secant steps over a cone step that spans a cliff (the step field) land up to a
            // few texels off; on smooth fields they are as good as binary refinement.
            QVERIFY(acc.fractionWithinOneTexel >= (field == "step" ? 0.8 : 0.99));
        }
    }

    // The GPU shaders and the CPU reference implementation of each method agree pixel by pixel.
    void shadersMatchCpuMethods_data() {
        QTest::addColumn<int>("method");
        for (Method m : allMethods) QTest::addRow("%s", methodName(m).data()) << int(m);
    }
    void shadersMatchCpuMethods() {
        QFETCH(int, method);
        const Method m = Method(method);
        static const Image depth = dimpleField(kField);
        const render::RenderSettings s = settingsAt(m, 45.0);
        const Image cone = methodUsesConeMap(m) ? conesFor(depth, m, false) : Image{};
        gl->setDepth(depth, s.depthScale, false, {}, cone, methodNeedsRelaxedCones(m) ? ConeKind::Relaxed : ConeKind::Conservative);
        Frame f = gl->render(s, kView, kView);
        HeightField field(depth, false);
        HitAccuracy acc = measureHits(f.rays, f.hits, field);
        Image normals = computeNormals(depth, s.depthScale, false);
        const HeightField coneField = cone.empty() ? HeightField() : HeightField(cone, false);
        ReliefSearch cpu(field, &normals, cone.empty() ? nullptr : &coneField);
        const MaxMipPyramid pyramid(depth);  // maxmip's twin traces the pyramid the renderer built
        cpu.setMaxMip(&pyramid);
        const double agree = agreementWithCpu(acc, cpu, m, s.steps, field, s.depthScale);
        qInfo("%s: GPU and CPU agree on %.2f%% of pixels", methodName(m).data(), 100 * agree);
        QVERIFY(agree >= 0.98);
    }

    // Known failure modes: with too few linear steps, thin spikes are skipped and grazing views
    // show stair steps. The error must fall as the linear steps rise, and be real at the default.
    void errorFallsWithLinearSteps_data() {
        QTest::addColumn<QString>("field");
        QTest::addColumn<double>("elevation");
        QTest::addColumn<int>("method");
        QTest::addRow("spikes EL45 relief") << QString("spikes") << 45.0 << int(Method::Relief);
        QTest::addRow("spikes EL15 relief") << QString("spikes") << 15.0 << int(Method::Relief);
        QTest::addRow("dimple EL15 relief") << QString("dimple") << 15.0 << int(Method::Relief);
        QTest::addRow("dimple EL15 linear") << QString("dimple") << 15.0 << int(Method::Linear);
        QTest::addRow("step EL15 linear") << QString("step") << 15.0 << int(Method::Linear);
    }
    void errorFallsWithLinearSteps() {
        QFETCH(QString, field);
        QFETCH(double, elevation);
        QFETCH(int, method);
        const Image depth = fieldByName(field);
        std::vector<double> wrong, mean;
        const int counts[] = {4, 10, 16, 32, 64, 128, 256, 512};
        for (int n : counts) {
            render::RenderSettings s = settingsAt(Method(method), elevation);
            s.steps.linear = n;
            HitAccuracy acc = run(depth, s);
            wrong.push_back(1.0 - acc.fractionWithinOneTexel);
            mean.push_back(acc.meanErrorTexels);
            qInfo("%s EL%g %s N=%d: %.2f%% off by more than one texel, mean %.3f texels", qPrintable(field), elevation,
                  methodName(Method(method)).data(), n, 100 * wrong.back(), mean.back());
        }
        for (std::size_t i = 1; i < wrong.size(); ++i) {
            // Linear search alone leaves up to one step of error everywhere, so only its mean error
            // falls steadily; searches that refine must also lose wrong hits steadily.
            if (Method(method) != Method::Linear)
                QVERIFY2(wrong[i] <= wrong[i - 1] + 0.003, "the share of wrong hits must not grow with more steps");
            QVERIFY2(mean[i] <= mean[i - 1] * 1.05 + 0.01, "the mean error must not grow with more steps");
        }
        QVERIFY2(wrong[1] >= 0.005, "the failure mode must be visible at the default 10 steps");
        QVERIFY2(mean.back() <= 0.25 * mean[1], "512 steps must cut the mean error at least fourfold");
        QVERIFY2(wrong.back() <= 0.5 * wrong[1] + 0.001, "512 steps must at least halve the wrong hits");
    }

    // The unsafe methods skip first intersections exactly where their CPU reference (the theory
    // of the search) says they must, and never report a hit before the true first one.
    void unsafeMethodsMissWhereTheorySays_data() {
        QTest::addColumn<int>("method");
        QTest::addColumn<QString>("field");
        QTest::addRow("binary on spikes") << int(Method::Binary) << QString("spikes");
        QTest::addRow("iterative parallax on step") << int(Method::ParallaxIterative) << QString("step");
        QTest::addRow("iterative parallax on pyramid") << int(Method::ParallaxIterative) << QString("pyramid");
    }
    void unsafeMethodsMissWhereTheorySays() {
        QFETCH(int, method);
        QFETCH(QString, field);
        const Method m = Method(method);
        const Image depth = fieldByName(field);
        const render::RenderSettings s = settingsAt(m, 45.0);
        HeightField hf(depth, false);
        Image normals = computeNormals(depth, s.depthScale, false);
        ReliefSearch cpu(hf, &normals);
        HitAccuracy acc = run(depth, s);
        std::size_t missed = 0, predicted = 0, classifiedAlike = 0, early = 0;
        for (const PixelHit& p : acc.pixels) {
            const double sx = p.ray.du / s.depthScale, sy = p.ray.dv / s.depthScale;
            const double vz = -1.0 / std::sqrt(1.0 + sx * sx + sy * sy);
            SearchResult r = cpu.run(m, ViewRay{p.ray, vz, sx * -vz, sy * -vz}, s.steps);
            const bool gpuMiss = p.errorTexels > 1.0;
            const bool cpuMiss = std::max(std::fabs(r.u - p.exact.u) * hf.width(), std::fabs(r.v - p.exact.v) * hf.height()) > 1.0;
            missed += gpuMiss;
            predicted += cpuMiss;
            classifiedAlike += gpuMiss == cpuMiss;
            if (m == Method::Binary && p.t < p.exact.t - 0.01) ++early;
        }
        const double n = double(acc.pixels.size());
        qInfo("%s on %s: %.1f%% miss the first intersection (CPU theory predicts %.1f%%), classified alike on %.2f%%",
              methodName(m).data(), qPrintable(field), 100 * missed / n, 100 * predicted / n, 100 * classifiedAlike / n);
        QVERIFY2(missed / n >= 0.01, "the unsafe method must visibly miss on this field");
        QVERIFY2(classifiedAlike / n >= 0.98, "misses must happen where the CPU reference predicts them");
        // Binary search converges to *a* crossing; the first one is the earliest of them all.
        if (m == Method::Binary) QVERIFY2(early / n <= 0.002, "binary search cannot hit before the first intersection");
    }
};

QTEST_APPLESS_MAIN(ReliefAccuracy)
#include "tst_relief_accuracy.moc"
