#include "ui/Viewport.hpp"

#include "core/lighting/LightSet.hpp"
#include "render/Camera.hpp"
#include "render/SceneUpload.hpp"
#include "ui/Document.hpp"
#include "ui/Scheduler.hpp"

#include <QElapsedTimer>
#include <glm/trigonometric.hpp>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QPainter>
#include <QRadialGradient>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace relievo::ui {

namespace {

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
    };
    std::vector<Marker> markers;  // environment lights, projected

protected:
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
        }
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
    // Every change repaints (the view is in every change set); nothing else happens here.
    connect(doc_, &Document::changed, this, qOverload<>(&QWidget::update));
    for (auto signal : {&Scheduler::sceneChanged, &Scheduler::conesChanged, &Scheduler::environmentChanged})
        connect(scheduler_, signal, this, &Viewport::sync);
    // The cone maps shown depend on the tiling of the document too (Scheduler::cone).
    connect(doc_, &Document::changed, this, [this](const ChangeSet& c) {
        if (c.has(Param::Tiling)) sync();
    });
    sync();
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
    }
    for (int k = 0; k < 2; ++k) {
        auto cone = scheduler_->cone(k == 0 ? ConeKind::Relaxed : ConeKind::Conservative);
        if (cone != cones_[k]) {
            cones_[k] = std::move(cone);
            conesPending_[k] = true;
        }
    }
    if (auto env = scheduler_->environment(); env != environment_) {
        environment_ = std::move(env);
        environmentPending_ = true;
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
    auto* overlay = findChild<Overlay*>("viewportOverlay");
    overlay->setGeometry(rect());
    if (!glOk_) return;
    try {
        if (pendingScene_) {
            renderer_->setScene(*pendingScene_);  // clears the renderer's cone maps
            pendingScene_.reset();
            hasScene_ = true;
            conesPending_[0] = conesPending_[1] = true;
        }
        if (environmentPending_) {
            render::uploadEnvironment(*renderer_, environment_ ? &environment_->environment : nullptr);
            environmentPending_ = false;
        }
        for (int k = 0; k < 2; ++k) {
            if (!conesPending_[k]) continue;
            const ConeKind kind = k == 0 ? ConeKind::Relaxed : ConeKind::Conservative;
            renderer_->setConeMap(cones_[k] ? cones_[k]->product.cone : Image{}, kind);
            conesPending_[k] = false;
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
        double scale = 1.0;
        if (interacting_ && fullFrameMs_ > 40.0) scale = std::clamp(std::sqrt(25.0 / fullFrameMs_), 0.25, 1.0);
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
        QElapsedTimer timer;
        timer.start();
        const unsigned fbo = defaultFramebufferObject();
        // GPU time arrives a frame or two late (the renderer never waits on its timer); until
        // then, and whenever submitting took longer, the CPU time of the calls stands in.
        double gpuMs = 0.0;
        bool gpuKnown = true;
        auto timed = [&](const render::FrameStats& f) {
            gpuMs += f.gpuMilliseconds;
            gpuKnown = gpuKnown && f.gpuFramesAgo >= 0;
        };
        if (p.splitView) {
            // Two methods side by side, each a full view of the model (as the seed's figures).
            const int half = w / 2;
            timed(renderer_->render(s, fbo, render::Renderer::Rect{0, 0, half, h}, scale));
            RenderSettings right = s;
            right.method = shown(p.splitMethod);
            timed(renderer_->render(right, fbo, render::Renderer::Rect{half, 0, w - half, h}, scale));
        } else {
            timed(renderer_->render(s, fbo, render::Renderer::Rect{0, 0, w, h}, scale));
        }
        const double cpuMs = timer.nsecsElapsed() * 1e-6;
        lastFrameMs_ = gpuKnown ? std::max(cpuMs, gpuMs) : cpuMs;
        lastScale_ = scale;
        if (scale >= 1.0) fullFrameMs_ = lastFrameMs_;
        QString text = p.splitView ? QString("%1 | %2").arg(QString::fromUtf8(methodName(p.render.method).data()),
                                                           QString::fromUtf8(methodName(p.splitMethod).data()))
                                   : QString::fromUtf8(methodName(p.render.method).data());
        if (substituting_) text += tr("  (interval until the cone map is ready)");
        text += QString("\n%1 ms  (%2 fps)").arg(lastFrameMs_, 0, 'f', 1).arg(1000.0 / std::max(lastFrameMs_, 1e-3), 0, 'f', 1);
        if (scale < 1.0) text += tr("  · preview %1%").arg(int(scale * 100));
        if (lightMode_) text += tr("\nLight mode (L): drag to move the light");
        overlay->text = text;
        drawLightIndicator(s);
        drawLightMarkers(s, p.probe.markers && s.lighting == LightingMode::LightSet && !p.splitView);
        if (s.lighting != LightingMode::PointLight && !environment_) text += tr("\n(no probe yet: choose one in the Probe panel)");
        overlay->text = text;
        overlay->update();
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
    for (const auto& l : lights.lights) {
        // On a sphere of radius 0.8 around the model; lights below the plane are not drawn.
        const glm::dvec3 w = probeToWorld(l.direction, placement, s.probeRotation);
        if (w.z <= 0.0) continue;
        const glm::dvec4 c = cam.projection * cam.view * glm::dvec4(w * 0.8, 1.0);
        if (c.w <= 0.0) continue;
        const QPointF at((c.x / c.w * 0.5 + 0.5) * width(), (0.5 - c.y / c.w * 0.5) * height());
        const double sum = l.power.x + l.power.y + l.power.z;
        const double peakChannel = std::max({l.power.x, l.power.y, l.power.z, 1e-12});
        const QColor color = QColor::fromRgbF(float(l.power.x / peakChannel), float(l.power.y / peakChannel), float(l.power.z / peakChannel));
        overlay->markers.push_back({at, color, 2.5 + 5.0 * std::sqrt(sum / std::max(peak, 1e-12))});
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
        cam.elevation = std::clamp(cam.elevation + delta.y() * 0.4, 1.0, 90.0);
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
    Project p = doc_->project();
    OrbitCamera cam = p.render.camera;
    cam.panX = cam.panY = 0.0;
    // Fit the plane's larger side in the vertical field of view with a margin.
    const double extent = std::max(1.0, sceneAspect_);
    cam.distance = 0.75 * extent / std::tan(glm::radians(cam.fovY) * 0.5);
    doc_->edit(tr("Frame model"), [&](Project& q) { q.render.camera = cam; });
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

QImage Viewport::grabRefined() {
    interacting_ = false;
    refineTimer_.stop();
    return grabFramebuffer();  // renders a fresh full-resolution frame
}

}  // namespace relievo::ui
