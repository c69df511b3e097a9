#pragma once
// The 3D view: a QOpenGLWidget hosting the render library. Left drag orbits, right drag pans,
// the wheel zooms, double-click frames the model; in light mode (L) the left drag moves the
// light's direction and the right drag / wheel its distance.
//
// Responsiveness rule: while the user drags, a frame whose previous full-resolution cost was
// over 40 ms is traced at a reduced scale (chosen so the expected cost is ~25 ms, never below a
// quarter of the resolution); 150 ms after the last interaction a full-resolution frame refines it.
#include "core/image/Image.hpp"
#include "core/project/Project.hpp"
#include "render/Renderer.hpp"

#include <QElapsedTimer>
#include <QOpenGLWidget>
#include <QTimer>

#include <memory>

namespace relievo::ui {

class Document;
class Scheduler;
struct ConeResult;
struct EnvironmentProduct;

class Viewport : public QOpenGLWidget {
    Q_OBJECT
public:
    // Shows what `scheduler` holds (scene, cone maps, environment) with the document's settings.
    Viewport(Document* document, Scheduler* scheduler, QWidget* parent = nullptr);
    ~Viewport() override;

    bool hasConeMap(ConeKind kind) const { return cones_[kind == ConeKind::Relaxed ? 0 : 1] != nullptr; }
    bool hasEnvironment() const { return environment_ != nullptr; }
    // True when a cone method is shown with interval mapping while its cone map is computed.
    bool showingSubstitute() const { return substituting_; }
    bool lightMode() const { return lightMode_; }
    void setLightMode(bool on);
    double lastFrameMilliseconds() const { return lastFrameMs_; }
    double lastRenderScale() const { return lastScale_; }
    bool refined() const { return lastScale_ >= 1.0 && !interacting_; }
    QString glRenderer() const { return glRenderer_; }
    void frameModel();
    // A full-resolution frame read back (for tests and --grab).
    QImage grabRefined();

signals:
    void frameRendered(double milliseconds, double scale);
    void lightModeChanged(bool on);
    void glReady(const QString& renderer);
    void renderError(const QString& message);

protected:
    void initializeGL() override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void mouseDoubleClickEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;

private:
    // Takes the scheduler's products that differ from the ones shown; uploads on the next paint.
    // Shared, never copied: a model can be gigabytes.
    void sync();
    void interacted();
    void drawLightIndicator(const RenderSettings& s);
    void drawLightMarkers(const RenderSettings& s, bool show);
    Document* doc_;
    Scheduler* scheduler_;
    std::unique_ptr<render::Renderer> renderer_;
    std::shared_ptr<const render::SceneTextures> scene_, pendingScene_;
    std::shared_ptr<const ConeResult> cones_[2];  // by the map's kind
    bool conesPending_[2] = {false, false};
    bool substituting_ = false;
    std::shared_ptr<const EnvironmentProduct> environment_;
    bool environmentPending_ = false;
    bool hasScene_ = false;
    bool glOk_ = false;
    bool lightMode_ = false;
    bool interacting_ = false;
    bool lightMoving_ = false;
    Qt::MouseButton dragButton_ = Qt::NoButton;
    QPoint lastPos_;
    QTimer refineTimer_;
    double fullFrameMs_ = 0.0;  // cost of the last full-resolution frame
    double lastFrameMs_ = 0.0;
    double lastScale_ = 1.0;
    QString glRenderer_;
    double sceneAspect_ = 1.0;
};

}  // namespace relievo::ui
