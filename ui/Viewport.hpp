#pragma once
// The 3D view: a QOpenGLWidget hosting the render library. Left drag orbits, right drag pans,
// the wheel zooms, double-click frames the model; in light mode (L) the left drag moves the
// light's direction and the right drag / wheel its distance.
//
// Responsiveness rule (docs/ARCHITECTURE.md, "Progressive frames"): one paint does at most
// about 40 ms of GL work. A frame that costs more (a light set of hundreds of lights) is drawn
// progressively by the renderer: a cheap preview at once (SH9, maybe at a reduced scale), then
// slices of refinement, one per event-loop turn, until the picture is complete. While the user
// drags, only the preview is drawn; 150 ms after the last interaction refinement resumes.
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
struct HorizonProduct;
struct MacroProduct;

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
    // The renderer has the horizon map of the shown model (Scheduler::horizon()), and frames
    // with horizon-map shadows march while the project asks for it without one (tests).
    bool rendererHasHorizonMap() const { return renderer_ && renderer_->hasHorizonMap(); }
    bool marchingForHorizon() const { return marchingForHorizon_; }
    bool lightMode() const { return lightMode_; }
    void setLightMode(bool on);
    // GL work of the last paint (one slice of a progressive picture), wall-clock milliseconds.
    double lastFrameMilliseconds() const { return lastFrameMs_; }
    double lastRenderScale() const { return lastScale_; }
    // The picture shown is complete (equal to the one-pass render) and of the current scene (no
    // scene or cone map still going in), and no drag is under way.
    bool refined() const { return complete_ && !interacting_ && !pendingScene_ && !conesPending_[0] && !conesPending_[1]; }
    // Progress of the picture shown: lights summed in it of the light set's (0 / 0 when the frame
    // is not a light set), and the estimated share of its work done.
    int lightsDone() const { return lightsDone_; }
    int lightsTotal() const { return lightsTotal_; }
    double refineFraction() const { return refineFraction_; }
    // Paints of the current picture so far (1 when it was complete at once).
    int slicesOfPicture() const { return slices_; }
    // The overlay's text (tests).
    QString overlayText() const;
    QString glRenderer() const { return glRenderer_; }
    // Whole model in view with a margin, for the widget's aspect ratio; elevations under 20°
    // (edge-on) go back to 45°. One undo step. With a macrostructure (a mesh, a geometry image,
    // the demo model) its bounding sphere is framed and orbited around (render::frameSphere).
    void frameModel();
    // The macrostructure shown (null: the plane) and the mesh the renderer has (tests).
    std::shared_ptr<const MacroProduct> shownMacro() const { return macro_; }
    bool rendererHasMesh() const { return renderer_ && renderer_->hasMesh(); }
    std::size_t rendererTriangles() const { return renderer_ ? renderer_->meshTriangles() : 0; }
    // Frames New and demo projects (no saved camera) once their scene is shown (the studio's
    // window turns it on; off for views built alone, as the tests' fixed cameras expect).
    void setFramesNewProjects(bool on) { framesNewProjects_ = on; }
    // The document's camera is the user's (restored unsaved work): a pending framing is dropped.
    void keepCamera();
    // The complete picture read back (for tests and --grab); drives the progressive slices to
    // the end itself when needed.
    QImage grabRefined();
    // The view's size in device pixels (what it renders).
    QSize pixelSize() const;
    // The radiance of the view (the project's settings and the method drawn; a split view's
    // left method at the whole size), rendered in one pass at pixelSize(): RGBA linear, row 0 at
    // the top, A = coverage. The compare view's real-time side. Empty before a scene is shown or
    // while products wait for the next paint to be uploaded.
    Image renderRadiance();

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
    OrbitCamera framedCamera(OrbitCamera cam) const;
    // New/demo projects (no saved camera) are framed once their scene is shown.
    void frameNewProjectWhenShown();
    void scheduleNextSlice();
    Document* doc_;
    Scheduler* scheduler_;
    std::unique_ptr<render::Renderer> renderer_;
    std::shared_ptr<const render::SceneTextures> scene_, pendingScene_;
    std::shared_ptr<const render::SceneTextures> uploadingScene_;  // the renderer's beginScene() of it is under way
    std::shared_ptr<const ConeResult> cones_[2];  // by the map's kind
    bool conesPending_[2] = {false, false};
    std::shared_ptr<const ConeResult> uploadingCone_[2];  // the renderer's beginConeMap() of it is under way
    bool substituting_ = false;
    std::shared_ptr<const EnvironmentProduct> environment_;
    bool environmentPending_ = false;
    // The horizon map shown, to be given to the renderer on the next paint.
    std::shared_ptr<const HorizonProduct> horizon_;
    bool horizonPending_ = false;
    bool marchingForHorizon_ = false;
    // The macrostructure shown, to be given to the renderer on the next paint.
    std::shared_ptr<const MacroProduct> macro_;
    bool meshPending_ = false;
    // A project's own camera (Open, restored work): the model it names is not framed when it lands.
    bool keepCameraForMacro_ = false;
    bool hasScene_ = false;
    bool glOk_ = false;
    bool lightMode_ = false;
    bool interacting_ = false;
    bool lightMoving_ = false;
    Qt::MouseButton dragButton_ = Qt::NoButton;
    QPoint lastPos_;
    QTimer refineTimer_;
    QTimer sliceTimer_;  // the next slice of a progressive picture
    bool finishPicture_ = false;  // grabRefined(): the next paint completes the picture
    bool complete_ = false;
    int lightsDone_ = 0, lightsTotal_ = 0;
    double refineFraction_ = 0.0;
    int slices_ = 0;
    bool framesNewProjects_ = false;
    bool framePending_ = false;
    OrbitCamera framePendingCamera_;
    double lastFrameMs_ = 0.0;
    double lastScale_ = 1.0;
    QString glRenderer_;
    double sceneAspect_ = 1.0;
};

}  // namespace relievo::ui
