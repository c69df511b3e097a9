#pragma once
// The studio's main window: the viewport, the dock panels, menus, the project's life cycle
// (New, Open, Save, Save As, recent projects, Save/Discard/Cancel) and the background jobs.
#include "core/cones/ConeMap.hpp"
#include "core/project/Project.hpp"
#include "core/relief/ReliefInputs.hpp"

#include <functional>
#include <memory>
#include <optional>

#include <QImage>
#include <QMainWindow>

class QLabel;
class QMenu;

namespace relievo::ui {

class Document;
class JobManager;
}
namespace relievo::render {
struct SceneTextures;
}
namespace relievo::ui {
class Viewport;
class ModelPanel;

// A model loaded on a pool thread, ready to hand to the viewport.
struct LoadedModel {
    ReliefInputs inputs;
    QImage depthThumb, colorThumb;
    QString info;
    Image cone;  // from an exported cone map, when the project names one
    ConeKind coneKind = ConeKind::Relaxed;
};

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    Document* document() const { return doc_; }
    JobManager* jobs() const { return jobs_; }
    Viewport* viewport() const { return viewport_; }

    // Opens a project; returns false (after telling the user) when it cannot.
    bool openProject(const QString& path);
    bool saveProjectAs(const QString& path);
    void newProject();
    // True once the current model is loaded and shown.
    bool modelReady() const { return modelReady_; }
    // Saves a screenshot of the whole window once a refined frame of the loaded model is shown,
    // then quits the application (exit code 0, or 1 on failure).
    void grabWhenReadyAndQuit(const QString& path);
    void resetLayout();
    // Loads the model `change` describes in the background; the document takes it (one undo
    // step) only once it has loaded. Cancel or failure leave everything as it was.
    void requestModel(const QString& text, const std::function<void(Project&)>& change);

    // Where dialogs would ask the user; tests replace them.
    std::function<QString(const QString& role, const QString& missingPath)> askForMovedFile;
    std::function<int(const QString& question)> askSaveDiscardCancel;  // QMessageBox::StandardButton

protected:
    void closeEvent(QCloseEvent* e) override;
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;

private:
    void buildMenus();
    void buildDocks();
    bool maybeSave();
    bool save();
    bool saveAs();
    void open();
    void loadModel();
    void updateTitle();
    void addRecent(const QString& path);
    void rebuildRecentMenu();
    void showError(const QString& message);

    Document* doc_;
    JobManager* jobs_;
    Viewport* viewport_;
    ModelPanel* modelPanel_ = nullptr;
    QMenu* recentMenu_ = nullptr;
    QMenu* viewMenu_ = nullptr;
    QLabel *fileLabel_, *sizeLabel_, *glLabel_, *jobLabel_, *modeLabel_;
    QByteArray defaultState_;
    void showModel(LoadedModel m, const Project& source);
    // Starts the cone-map jobs the shown methods need (cache first); interval shows meanwhile.
    void ensureConeMaps();
    // Loads the probe (or makes the sky), runs median cut and SH9 in the background when the
    // project's probe inputs change; the viewport and the Probe panel get the result.
    void updateEnvironment();
    ProbeInputs appliedProbe_;
    bool environmentApplied_ = false;
    int environmentJob_ = 0;
    class ProbePanel* probePanel_ = nullptr;
    void cancelConeJobs();
    int coneJob_[2] = {0, 0};
    int loadJob_ = 0;
    int normalsJob_ = 0;
    // The model inputs of a requestModel() load in flight: later requests build on them.
    std::optional<ModelInputs> pendingModel_;
    bool modelReady_ = false;
    // What the viewport shows, and the project settings it was made from.
    std::shared_ptr<const render::SceneTextures> shown_;
    Project shownFor_;
};

}  // namespace relievo::ui
