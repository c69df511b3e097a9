#include "ui/Viewport.hpp"

#include "core/lighting/LightSet.hpp"
#include "render/Camera.hpp"
#include "render/SceneUpload.hpp"
#include "ui/Document.hpp"
#include "ui/Scheduler.hpp"
#include "ui/StatusText.hpp"

#include <QElapsedTimer>
#include <glm/trigonometric.hpp>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QPainter>
#include <QRadialGradient>
#include <QWheelEvent>

#include <QLinearGradient>
#include <QPainterPath>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/scene/Scene.hpp"

namespace relievo::ui {

namespace {

// GL work per paint (one event-loop turn): the rest of the turn is the event loop's.
constexpr double frameBudgetMs = 40.0;
// Camera elevation reachable by dragging: never edge-on, never exactly overhead.
constexpr double minDragElevation = 5.0, maxDragElevation = 89.0;

// relief.frag's heat map of depth fetches: h = fetches / 32 in [0, 1], blue to red.
QColor heatColor(double h) {
    auto c = [](double v) { return std::clamp(v, 0.0, 1.0); };
    return QColor::fromRgbF(float(c(1.5 - std::abs(4.0 * h - 3.0))), float(c(1.5 - std::abs(4.0 * h - 2.0))),
                            float(c(1.5 - std::abs(4.0 * h - 1.0))));
}

// A light marker's colour on a log scale of its power relative to the strongest light: dim
// blue-grey (1/1000 or less) through yellow to a hot orange-white (the strongest).
QColor powerColor(double relative) {
    const double t = std::clamp(1.0 + std::log10(std::max(relative, 1e-12)) / 3.0, 0.0, 1.0);
    const QColor stops[] = {QColor(90, 110, 150), QColor(120, 190, 230), QColor(250, 220, 90), QColor(255, 140, 40)};
    const double x = t * 3.0;
    const int i = std::min(2, int(x));
    const double f = x - i;
    auto mix = [&](int a, int b) { return int(std::lround(a + (b - a) * f)); };
    return QColor(mix(stops[i].red(), stops[i + 1].red()), mix(stops[i].green(), stops[i + 1].green()),
                  mix(stops[i].blue(), stops[i + 1].blue()));
}

// The same model (demo model, geometry image or mesh file), whatever its triangle size.
bool sameMacroModel(const std::optional<scene::MacroKey>& key, const std::shared_ptr<const MacroProduct>& shown) {
    if (!key || !shown) return !key && !shown;
    return key->demoModel == shown->key.demoModel && key->geometryPath == shown->key.geometryPath &&
           key->meshPath == shown->key.meshPath;
}

void* qtProc(const char* name) {
    return reinterpret_cast<void*>(QOpenGLContext::currentContext()->getProcAddress(name));
}

// Drawn over the GL image: the frame-time readout, the mode, and the light while it moves.
class Overlay : public QWidget {
public:
    explicit Overlay(QWidget* parent) : QWidget(parent) {
        setAttribute(Qt::WA_TransparentForMouseEvents);
        setAttribute(Qt::WA_NoSystemBackground);
    }
    QString text;
    bool showLight = false;
    QPointF lightFrom, lightTo;
    struct Marker {
        QPointF at;
        QColor color;
        double radius;
        bool strongest = false;
    };
    std::vector<Marker> markers;  // environment lights, projected, weakest first
    bool heatLegend = false;      // the fetch heat map's colour bar

protected:
    // Bottom left: the ramp of relief.frag's heat map, 0 to 32 or more depth fetches.
    void drawHeatLegend(QPainter& p) {
        const QFontMetrics fm = p.fontMetrics();
        const QString low = QStringLiteral("0"), high = tr("32+ fetches");
        const int barW = 160, barH = 12;
        const QRect box(8, height() - 8 - (barH + fm.height() + 14), barW + 16, barH + fm.height() + 14);
        p.fillRect(box, QColor(0, 0, 0, 150));
        const QRect bar(box.left() + 8, box.top() + 6, barW, barH);
        QLinearGradient ramp(bar.topLeft(), bar.topRight());
        for (int i = 0; i <= 16; ++i) ramp.setColorAt(i / 16.0, heatColor(i / 16.0));
        p.fillRect(bar, ramp);
        p.setPen(Qt::white);
        p.drawText(QRect(bar.left(), bar.bottom() + 3, barW, fm.height()), Qt::AlignLeft, low);
        p.drawText(QRect(bar.left(), bar.bottom() + 3, barW, fm.height()), Qt::AlignRight, high);
    }

    void paintEvent(QPaintEvent*) override {
        QPainter p(this);
        p.setRenderHint(QPainter::Antialiasing);
        QFont f = font();
        f.setPointSizeF(f.pointSizeF() * 0.95);
        p.setFont(f);
        const QRect box = p.fontMetrics().boundingRect(QRect(0, 0, 400, 100), Qt::AlignLeft, text).adjusted(-6, -4, 6, 4);
        p.fillRect(box.translated(8 - box.left(), 8 - box.top()), QColor(0, 0, 0, 150));
        p.setPen(Qt::white);
        p.drawText(QRect(14, 12, box.width(), box.height()), Qt::AlignLeft, text);
        for (const Marker& m : markers) {
            // A small lit sphere: a radial gradient from a highlight to the light's colour.
            QRadialGradient shade(m.at - QPointF(m.radius * 0.35, m.radius * 0.35), m.radius * 1.3);
            shade.setColorAt(0.0, m.color.lighter(170));
            shade.setColorAt(0.6, m.color);
            shade.setColorAt(1.0, m.color.darker(220));
            p.setPen(QPen(QColor(0, 0, 0, 120), 0.8));
            p.setBrush(shade);
            p.drawEllipse(m.at, m.radius, m.radius);
            if (m.strongest) {  // the sun: a ring around it
                p.setBrush(Qt::NoBrush);
                p.setPen(QPen(QColor(255, 235, 150, 220), 1.5));
                p.drawEllipse(m.at, m.radius + 4.0, m.radius + 4.0);
            }
        }
        if (heatLegend) drawHeatLegend(p);
        if (showLight) {
            p.setPen(QPen(QColor(255, 220, 80), 2.0));
            p.drawLine(lightFrom, lightTo);
            p.setBrush(QColor(255, 220, 80));
            p.drawEllipse(lightTo, 6.0, 6.0);
        }
    }
};

}  // namespace

Viewport::Viewport(Document* document, Scheduler* scheduler, QWidget* parent)
    : QOpenGLWidget(parent), doc_(document), scheduler_(scheduler) {
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(320, 240);
    auto* overlay = new Overlay(this);
    overlay->setObjectName("viewportOverlay");
    refineTimer_.setSingleShot(true);
    refineTimer_.setInterval(150);
    connect(&refineTimer_, &QTimer::timeout, this, [this] {
        interacting_ = false;
        update();
    });
    sliceTimer_.setSingleShot(true);
    sliceTimer_.setInterval(1);
    connect(&sliceTimer_, &QTimer::timeout, this, qOverload<>(&QWidget::update));
    // Every change repaints (the view is in every change set); nothing else happens here.
    connect(doc_, &Document::changed, this, qOverload<>(&QWidget::update));
    for (auto signal : {&Scheduler::sceneChanged, &Scheduler::conesChanged, &Scheduler::environmentChanged,
                        &Scheduler::productStateChanged, &Scheduler::shownMacroChanged, &Scheduler::horizonChanged})
        connect(scheduler_, signal, this, &Viewport::sync);
    // The cone maps shown depend on the tiling of the document too (Scheduler::cone).
    connect(doc_, &Document::changed, this, [this](const ChangeSet& c) {
        if (c.has(Param::Tiling)) sync();
        if (c.params == ChangeSet::all().params) {
            // Open (or restored work): the project's camera is its own, the model it names is not
            // framed when it lands; unless the view shows that model already (nothing will land).
            const auto want = scene::macroKey(doc_->project());
            keepCameraForMacro_ = !doc_->filePath().isEmpty() && !sameMacroModel(want, macro_);
        } else if (c.touches(Product::Macro)) {
            keepCameraForMacro_ = false;  // the user chose another model: it is framed when it lands
        }
        // New and the demo at start (a document reset to an unsaved demo project) carry no saved
        // camera: frame the model once it is shown. A project file's camera is kept as saved
        // (project files do not say whether the camera was ever set, so only these are framed).
        if (framesNewProjects_ && c.params == ChangeSet::all().params && doc_->filePath().isEmpty() && doc_->project().model.demo) {
            framePending_ = true;
            framePendingCamera_ = doc_->project().render.camera;
            frameNewProjectWhenShown();
        }
    });
    sync();
}

void Viewport::keepCamera() {
    framePending_ = false;
    keepCameraForMacro_ = !sameMacroModel(scene::macroKey(doc_->project()), macro_);
}

void Viewport::frameNewProjectWhenShown() {
    if (!framePending_) return;
    if (!(doc_->project().render.camera == framePendingCamera_) || !doc_->project().model.demo) {
        framePending_ = false;  // the user moved the camera, or loaded something else, first
        return;
    }
    const auto scene = scheduler_->scene();
    if (!scene || !(scene->key == scene::normalsKey(doc_->project())) || width() <= 0 || height() <= 0) return;
    framePending_ = false;
    sceneAspect_ = scene->textures->depth.aspect();
    const OrbitCamera cam = framedCamera(doc_->project().render.camera);
    // Not an edit: the project's camera was never chosen; no undo step, no modified mark.
    doc_->setDerived([&](Project& q) { q.render.camera = cam; });
}

void Viewport::scheduleNextSlice() {
    // A timer, not a queued call (QTimer::singleShot(0) posts an event, and posted events run
    // in one pass with the repaint they post in turn, starving the timers): the event loop
    // turns (input, timers, other widgets) between slices.
    if (!sliceTimer_.isActive()) sliceTimer_.start();
}

QString Viewport::overlayText() const {
    const auto* overlay = findChild<const Overlay*>("viewportOverlay");
    return overlay ? overlay->text : QString();
}

Viewport::~Viewport() {
    if (renderer_ && glOk_) {
        makeCurrent();
        renderer_->release();
        doneCurrent();
    }
}

void Viewport::sync() {
    if (const auto scene = scheduler_->scene(); scene && scene->textures != scene_) {
        scene_ = scene->textures;
        pendingScene_ = scene_;
        sceneAspect_ = scene_->depth.aspect();
        frameNewProjectWhenShown();
    }
    for (int k = 0; k < 2; ++k) {
        auto cone = scheduler_->cone(k == 0 ? ConeKind::Relaxed : ConeKind::Conservative);
        if (cone != cones_[k]) {
            cones_[k] = std::move(cone);
            conesPending_[k] = true;
        }
    }
    // The horizon map follows the shown model: another model's (or tiling's) is dropped at once.
    if (auto horizon = scheduler_->horizon(); horizon != horizon_) {
        horizon_ = std::move(horizon);
        horizonPending_ = true;
    }
    if (auto env = scheduler_->environment(); env != environment_) {
        environment_ = std::move(env);
        environmentPending_ = true;
    }
    if (auto macro = scheduler_->shownMacro(); macro != macro_) {
        const bool newModel = !sameMacroModel(macro ? std::optional<scene::MacroKey>(macro->key) : std::nullopt, macro_);
        macro_ = std::move(macro);
        meshPending_ = true;
        // A newly chosen model (not another triangle size of the same one) is framed and
        // orbited around; back to the plane, the orbit centre is the plane's again. Not an
        // edit: the choice of the model is the undo step (undoing it restores the camera).
        if (newModel && !keepCameraForMacro_) {
            const OrbitCamera cam = framedCamera(doc_->project().render.camera);
            doc_->setDerived([&](Project& q) { q.render.camera = cam; });
        }
        if (newModel) keepCameraForMacro_ = false;
    }
    update();
}

void Viewport::setLightMode(bool on) {
    if (on == lightMode_) return;
    lightMode_ = on;
    emit lightModeChanged(on);
    update();
}

void Viewport::initializeGL() {
    renderer_ = std::make_unique<render::Renderer>();
    try {
        renderer_->initialize(&qtProc, [] { return static_cast<void*>(QOpenGLContext::currentContext()); });
        glOk_ = true;
        glRenderer_ = QString::fromStdString(renderer_->glRendererName());
        emit glReady(glRenderer_);
    } catch (const std::exception& e) {
        glOk_ = false;
        emit renderError(QString::fromStdString(e.what()));
    }
}

void Viewport::paintGL() {
    // A grabRefined() request is for this paint only, whatever it ends up drawing.
    const bool finishPicture = finishPicture_;
    finishPicture_ = false;
    auto* overlay = findChild<Overlay*>("viewportOverlay");
    overlay->setGeometry(rect());
    if (!glOk_) return;
    try {
        // A new scene goes in over several paints (a 4096² one is hundreds of megabytes of
        // uploads); meanwhile the previous model is drawn as it was, or "Loading… n %" shown.
        bool sceneComing = false;
        if (pendingScene_) {
            if (uploadingScene_ != pendingScene_) {
                renderer_->beginScene(pendingScene_);
                uploadingScene_ = pendingScene_;
            }
            if (renderer_->continueScene(finishPicture ? std::numeric_limits<double>::infinity() : frameBudgetMs)) {
                // In: as setScene(), which clears the renderer's cone maps and horizon map.
                renderer_->restartProgressive();
                pendingScene_.reset();
                uploadingScene_.reset();
                hasScene_ = true;
                conesPending_[0] = conesPending_[1] = true;
                uploadingCone_[0].reset();  // a new scene dropped any unfinished cone upload
                uploadingCone_[1].reset();
                horizonPending_ = true;
            } else {
                sceneComing = true;
                scheduleNextSlice();
                if (!hasScene_) {
                    renderer_->clearTarget(defaultFramebufferObject(), doc_->project().render.background);
                    overlay->text = tr("Loading… %1 %").arg(int(renderer_->sceneUploadFraction() * 100.0));
                    overlay->update();
                    return;
                }
            }
        }
        if (meshPending_ && !sceneComing) {  // the new model's mesh waits for its scene
            renderer_->setMesh(macro_ ? macro_->macro.mesh : nullptr, macro_ ? macro_->macro.holeMask : Image{});
            meshPending_ = false;
        }
        if (environmentPending_) {
            render::uploadEnvironment(*renderer_, environment_ ? &environment_->environment : nullptr);
            environmentPending_ = false;
        }
        bool conesUploading = false;
        for (int k = 0; k < 2; ++k) {
            if (!conesPending_[k] || sceneComing) continue;
            const ConeKind kind = k == 0 ? ConeKind::Relaxed : ConeKind::Conservative;
            // No restart here: a picture restarts when the cone map its method reads changes
            // (the progressive key holds that texture), not when the other kind lands. A map goes
            // in over several paints (a 4096² one is 128 MB); the picture goes on meanwhile.
            if (uploadingCone_[k] != cones_[k] || !cones_[k]) {
                renderer_->beginConeMap(cones_[k] ? std::shared_ptr<const Image>(cones_[k], &cones_[k]->product.cone) : nullptr, kind);
                uploadingCone_[k] = cones_[k];
            }
            if (renderer_->continueConeMap(kind, finishPicture ? std::numeric_limits<double>::infinity() : 0.5 * frameBudgetMs)) {
                conesPending_[k] = false;
                uploadingCone_[k].reset();
            } else {
                conesUploading = true;
            }
        }
        if (horizonPending_ && !sceneComing) {
            // Light sets asking for horizon shadows march without it: a picture begun so is
            // started again with the map (and one begun with it, when it goes).
            const bool had = renderer_->hasHorizonMap();
            renderer_->setHorizonMap(horizon_ ? horizon_->map : HorizonMap{});
            if (had || renderer_->hasHorizonMap()) renderer_->restartProgressive();
            horizonPending_ = false;
        }
        const qreal dpr = devicePixelRatioF();
        // Rounded as QOpenGLWidget sizes its framebuffer (QSize * qreal), or a fractional scale
        // factor leaves the last column or row unrendered.
        const int w = std::max(1, qRound(width() * dpr)), h = std::max(1, qRound(height() * dpr));
        if (!hasScene_) {
            renderer_->clearTarget(defaultFramebufferObject(), doc_->project().render.background);
            overlay->text = tr("Loading…");
            overlay->update();
            return;
        }
        const Project& p = doc_->project();
        RenderSettings s = p.render;
        // A cone method whose cone map is still being computed shows interval mapping meanwhile.
        substituting_ = false;
        auto shown = [&](Method m) {
            if (renderer_->canRender(m)) return m;
            substituting_ = true;
            return Method::Interval;
        };
        s.method = shown(s.method);
        const unsigned fbo = defaultFramebufferObject();
        // One slice of GL work per paint: the budget is split between the halves of a split view;
        // grabRefined() asks for the whole picture at once.
        render::Renderer::ProgressiveOptions options;
        options.budgetMilliseconds = finishPicture ? std::numeric_limits<double>::infinity() : frameBudgetMs;
        options.previewOnly = interacting_ && !finishPicture;
        std::vector<render::Renderer::ProgressiveStatus> parts;
        if (p.splitView) {
            // Two methods side by side, each a full view of the model (as the seed's figures).
            const int half = w / 2;
            options.budgetMilliseconds *= 0.5;
            options.view = 0;
            parts.push_back(renderer_->renderProgressive(s, fbo, render::Renderer::Rect{0, 0, half, h}, options));
            RenderSettings right = s;
            right.method = shown(p.splitMethod);
            options.view = 1;
            parts.push_back(renderer_->renderProgressive(right, fbo, render::Renderer::Rect{half, 0, w - half, h}, options));
        } else {
            parts.push_back(renderer_->renderProgressive(s, fbo, render::Renderer::Rect{0, 0, w, h}, options));
        }
        bool restarted = false, complete = true, preview = false;
        double scale = 1.0, pictureMs = 0.0, fraction = 0.0;
        lightsDone_ = lightsTotal_ = 0;
        lastFrameMs_ = 0.0;
        bool drew = false;
        bool first = true;
        for (const auto& part : parts) {
            drew = drew || part.chunks > 0 || part.restarted;
            restarted = restarted || part.restarted;
            complete = complete && part.complete;
            preview = preview || part.preview;
            scale = std::min(scale, part.previewScale);
            lastFrameMs_ += part.sliceMilliseconds;
            pictureMs = std::max(pictureMs, part.pictureMilliseconds);
            fraction += part.fraction / double(parts.size());
            // The halves of a split view share one light set: the slower half is the progress.
            lightsDone_ = first ? part.lightsDone : std::min(lightsDone_, part.lightsDone);
            lightsTotal_ = std::max(lightsTotal_, part.lightsTotal);
            first = false;
        }
        // A repaint of a finished picture (exposure, a hover) is not a slice of it.
        if (restarted) slices_ = 1;
        else if (drew) ++slices_;
        complete_ = complete;
        refineFraction_ = fraction;
        lastScale_ = preview ? scale : 1.0;
        QString text = p.splitView ? QString("%1 | %2").arg(QString::fromUtf8(methodName(p.render.method).data()),
                                                           QString::fromUtf8(methodName(p.splitMethod).data()))
                                   : QString::fromUtf8(methodName(p.render.method).data());
        if (substituting_) {
            // What the Scheduler says of each asked cone map: computing, cancelled or failed.
            QStringList notes;
            auto note = [&](Method asked) {
                const QString t = coneStatusText(*scheduler_, renderer_->canRender(asked) ? asked : Method::Interval, asked);
                if (!t.isEmpty() && !notes.contains(t)) notes << t;
            };
            note(p.render.method);
            if (p.splitView) note(p.splitMethod);
            if (!notes.isEmpty()) text += QStringLiteral("  (%1)").arg(notes.join(QStringLiteral("; ")));
        }
        // Horizon-map shadows asked for, the map not there yet (computing, cancelled, failed).
        const QString horizonNote = horizonStatusText(*scheduler_, renderer_->hasHorizonMap());
        marchingForHorizon_ = !horizonNote.isEmpty();
        if (marchingForHorizon_) text += QStringLiteral("\n(%1)").arg(horizonNote);
        if (complete && slices_ == 1) {
            // A picture drawn in one paint: its GL time is the frame time (the picture's, not this
            // paint's: a repaint of a finished picture does no GL work).
            text += tr("\n%1 ms per frame (%2 fps)").arg(pictureMs, 0, 'f', 1).arg(1000.0 / std::max(pictureMs, 1e-3), 0, 'f', 1);
        } else if (complete) {
            text += tr("\ncomplete: %1 s of GL work in %2 slices").arg(pictureMs / 1000.0, 0, 'f', 2).arg(slices_);
        } else {
            const QString progress = lightsTotal_ > 0 ? tr("lights %1 / %2").arg(lightsDone_).arg(lightsTotal_)
                                                      : tr("refining %1 %").arg(int(fraction * 100.0));
            text += tr("\n%1  ·  slice %2 ms, %3 s so far").arg(progress).arg(lastFrameMs_, 0, 'f', 0).arg(pictureMs / 1000.0, 0, 'f', 1);
            if (preview) text += interacting_ ? tr("\npreview while dragging") : tr("\npreview");
            if (preview && scale < 1.0) text += tr(" at %1%").arg(int(scale * 100));
            if (preview && lightsTotal_ > 0) text += tr(" (SH9, unshadowed)");
        }
        if (sceneComing) text += tr("\nLoading the new model… %1 %").arg(int(renderer_->sceneUploadFraction() * 100.0));
        if (lightMode_) text += tr("\nLight mode (L): drag to move the light");
        drawLightIndicator(s);
        drawLightMarkers(s, p.probe.markers && s.lighting == LightingMode::LightSet && !p.splitView);
        if (s.lighting != LightingMode::PointLight && !environment_) text += tr("\n(no probe yet: choose one in the Probe panel)");
        overlay->text = text;
        overlay->heatLegend = s.display == DisplayMode::HitSteps;
        overlay->update();
        if ((!complete && !interacting_) || conesUploading) scheduleNextSlice();
        emit frameRendered(lastFrameMs_, scale);
    } catch (const std::exception& e) {
        emit renderError(QString::fromStdString(e.what()));
    }
}

void Viewport::drawLightIndicator(const RenderSettings& s) {
    auto* overlay = findChild<Overlay*>("viewportOverlay");
    overlay->showLight = lightMode_ && (lightMoving_ || interacting_);
    if (!overlay->showLight) return;
    const auto cam = render::cameraMatrices(s.camera, double(width()) / std::max(1, height()));
    const glm::dvec3 dir = render::directionFromAngles(s.light.azimuth, s.light.elevation);
    auto project = [&](const glm::dvec3& p) {
        glm::dvec4 c = cam.projection * cam.view * glm::dvec4(p, 1.0);
        return QPointF((c.x / c.w * 0.5 + 0.5) * width(), (0.5 - c.y / c.w * 0.5) * height());
    };
    overlay->lightFrom = project(glm::dvec3(0.0));
    overlay->lightTo = project(dir * (s.light.isPoint ? std::min(s.light.distance, 1.0) : 0.6));
}

void Viewport::drawLightMarkers(const RenderSettings& s, bool show) {
    auto* overlay = findChild<Overlay*>("viewportOverlay");
    overlay->markers.clear();
    if (!show || !environment_ || !environment_->environment.lights) return;
    const LightSet& lights = *environment_->environment.lights;
    const auto cam = render::cameraMatrices(s.camera, double(width()) / std::max(1, height()));
    double peak = 0;
    for (const auto& l : lights.lights) peak = std::max(peak, l.power.x + l.power.y + l.power.z);
    const ProbePlacement placement = s.probeOnFloor ? ProbePlacement::Floor : ProbePlacement::Wall;
    // Size ~ sqrt(power / strongest) (area ~ power), colour on a log scale of it; the strongest
    // (within 80 % of the peak: the sun) is ringed. Drawn weakest first, so the strong lie on top.
    std::vector<const SampledLight*> order;
    for (const auto& l : lights.lights) order.push_back(&l);
    std::stable_sort(order.begin(), order.end(), [](const SampledLight* a, const SampledLight* b) {
        return a->power.x + a->power.y + a->power.z < b->power.x + b->power.y + b->power.z;
    });
    for (const SampledLight* light : order) {
        const SampledLight& l = *light;
        // On a sphere of radius 0.8 around the model; lights below the plane are not drawn.
        const glm::dvec3 w = probeToWorld(l.direction, placement, s.probeRotation);
        if (w.z <= 0.0) continue;
        const glm::dvec4 c = cam.projection * cam.view * glm::dvec4(w * 0.8, 1.0);
        if (c.w <= 0.0) continue;
        const QPointF at((c.x / c.w * 0.5 + 0.5) * width(), (0.5 - c.y / c.w * 0.5) * height());
        const double relative = (l.power.x + l.power.y + l.power.z) / std::max(peak, 1e-300);
        overlay->markers.push_back({at, powerColor(relative), 2.0 + 10.0 * std::sqrt(relative), relative >= 0.8});
    }
}

void Viewport::interacted() {
    interacting_ = true;
    refineTimer_.start();
}

void Viewport::mousePressEvent(QMouseEvent* e) {
    dragButton_ = e->button();
    lastPos_ = e->position().toPoint();
    lightMoving_ = lightMode_;
}

void Viewport::mouseMoveEvent(QMouseEvent* e) {
    if (dragButton_ == Qt::NoButton) return;
    const QPoint pos = e->position().toPoint();
    const QPoint delta = pos - lastPos_;
    lastPos_ = pos;
    OrbitCamera cam = doc_->project().render.camera;
    Light light = doc_->project().render.light;
    if (lightMode_) {
        if (dragButton_ == Qt::LeftButton) {
            light.azimuth -= delta.x() * 0.5;
            light.elevation = std::clamp(light.elevation - delta.y() * 0.5, 1.0, 90.0);
        } else if (dragButton_ == Qt::RightButton) {
            light.isPoint = true;
            light.distance = std::clamp(light.distance * std::exp(delta.y() * 0.01), 0.05, 100.0);
        }
    } else if (dragButton_ == Qt::LeftButton) {
        cam.azimuth -= delta.x() * 0.4;
        // Within 5..89°; a saved camera outside the range may move back into it, never further out.
        const double lo = std::min(minDragElevation, cam.elevation), hi = std::max(maxDragElevation, cam.elevation);
        cam.elevation = std::clamp(cam.elevation + delta.y() * 0.4, lo, hi);
    } else if (dragButton_ == Qt::RightButton || dragButton_ == Qt::MiddleButton) {
        // Pan in the view's horizontal plane, scaled so the model follows the cursor.
        const double k = cam.distance * std::tan(glm::radians(cam.fovY) * 0.5) * 2.0 / std::max(1, height());
        const double a = glm::radians(cam.azimuth);
        const double rx = -std::sin(a), ry = std::cos(a);  // screen right on the plane
        const double fx = -std::cos(a), fy = -std::sin(a);  // screen up (away from the camera)
        cam.panX -= (delta.x() * rx - delta.y() * fx) * k;
        cam.panY -= (delta.x() * ry - delta.y() * fy) * k;
    }
    interacted();
    doc_->setViewWithoutUndo(cam, light);
}

void Viewport::mouseReleaseEvent(QMouseEvent*) {
    if (dragButton_ != Qt::NoButton) doc_->commitView(lightMode_ ? tr("Move light") : tr("Move camera"));
    dragButton_ = Qt::NoButton;
    lightMoving_ = false;
    update();
}

void Viewport::mouseDoubleClickEvent(QMouseEvent*) { frameModel(); }

void Viewport::frameModel() {
    const OrbitCamera cam = framedCamera(doc_->project().render.camera);
    doc_->edit(tr("Frame model"), [&](Project& q) { q.render.camera = cam; });
}

OrbitCamera Viewport::framedCamera(OrbitCamera cam) const {
    const double viewAspect = double(std::max(1, width())) / std::max(1, height());
    if (macro_) {  // the model's bounding sphere, orbited around its centre
        render::frameSphere(cam, macro_->macro.centre, macro_->macro.radius, viewAspect);
        return cam;
    }
    cam.panX = cam.panY = 0.0;
    cam.targetX = cam.targetY = cam.targetZ = 0.0;  // the plane's centre
    if (cam.elevation < 20.0) cam.elevation = 45.0;  // edge-on views show nothing of the relief
    // The nearest distance at which the model's box (the plane and the relief below it) lies
    // inside 90 % of the view both ways, for this widget's aspect ratio: bisection on the
    // distance, the projection of a fixed box shrinking as the camera backs away.
    const double halfH = 0.5 * sceneAspect_, depth = doc_->project().render.depthScale;
    auto fits = [&](double distance) {
        OrbitCamera c = cam;
        c.distance = distance;
        const auto m = render::cameraMatrices(c, viewAspect);
        for (double x : {-0.5, 0.5})
            for (double y : {-halfH, halfH})
                for (double z : {0.0, -depth}) {
                    const glm::dvec4 p = m.projection * m.view * glm::dvec4(x, y, z, 1.0);
                    if (p.w <= 1e-9 || std::abs(p.x / p.w) > 0.9 || std::abs(p.y / p.w) > 0.9) return false;
                }
        return true;
    };
    double lo = 0.05, hi = 100.0;
    if (!fits(hi)) {
        cam.distance = hi;
        return cam;
    }
    for (int i = 0; i < 60; ++i) {
        const double mid = std::sqrt(lo * hi);
        (fits(mid) ? hi : lo) = mid;
    }
    cam.distance = hi;
    return cam;
}

void Viewport::wheelEvent(QWheelEvent* e) {
    const double steps = e->angleDelta().y() / 120.0;
    OrbitCamera cam = doc_->project().render.camera;
    Light light = doc_->project().render.light;
    if (lightMode_) {
        light.isPoint = true;
        light.distance = std::clamp(light.distance * std::pow(0.9, steps), 0.05, 100.0);
    } else {
        cam.distance = std::clamp(cam.distance * std::pow(0.9, steps), 0.05, 100.0);
    }
    interacted();
    doc_->setViewWithoutUndo(cam, light);
    // Consecutive wheel notches are one undo step.
    doc_->commitView(lightMode_ ? tr("Move light") : tr("Zoom"), lightMode_ ? UndoId::LightWheel : UndoId::Zoom);
}

void Viewport::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_L && e->modifiers() == Qt::NoModifier) {
        setLightMode(!lightMode_);
        return;
    }
    if (e->key() == Qt::Key_F && e->modifiers() == Qt::NoModifier) {
        frameModel();
        return;
    }
    QOpenGLWidget::keyPressEvent(e);
}

QSize Viewport::pixelSize() const {
    const qreal dpr = devicePixelRatioF();
    return {std::max(1, qRound(width() * dpr)), std::max(1, qRound(height() * dpr))};
}

Image Viewport::renderRadiance() {
    if (!glOk_ || !hasScene_ || !renderer_) return {};
    if (pendingScene_ || meshPending_ || environmentPending_ || conesPending_[0] || conesPending_[1] || horizonPending_) return {};
    const QSize size = pixelSize();
    Image out;
    makeCurrent();
    try {
        // The finished progressive picture is already on the GPU: read it back (no frame is
        // drawn, the event loop does not wait on 1024 shadowed lights). A split view shows two
        // methods in halves, so it draws the one method once, at full quality.
        if (complete_ && !doc_->project().splitView) {
            out = renderer_->readProgressiveRadiance(0);
            if (out.width == size.width() && out.height == size.height()) {
                doneCurrent();
                return out;
            }
            out = {};
        }
        RenderSettings s = doc_->project().render;
        if (!renderer_->canRender(s.method)) s.method = Method::Interval;  // as paintGL substitutes
        QOpenGLFramebufferObject target(size);
        renderer_->render(s, target.handle(), size.width(), size.height());
        out = renderer_->readRadiance();
    } catch (const std::exception& e) {
        emit renderError(QString::fromStdString(e.what()));
    }
    doneCurrent();
    return out;
}

QImage Viewport::grabRefined() {
    interacting_ = false;
    refineTimer_.stop();
    finishPicture_ = true;  // the paint grabFramebuffer() makes completes the picture
    return grabFramebuffer();
}

}  // namespace relievo::ui
