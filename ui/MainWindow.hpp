#pragma once
// The studio's main window: the chrome around the pipeline. The viewport, the dock panels,
// menus, the project's life cycle (New, Open, Save, Save As, recent projects,
// Save/Discard/Cancel), drops, the status bar. What to build and when is the Scheduler's.
#include "core/project/Project.hpp"

#include <functional>

#include <QMainWindow>

class QLabel;
class QMenu;

namespace relievo::ui {

class Document;
class JobManager;
class ModelPanel;
class Scheduler;
class Viewport;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    Document* document() const { return doc_; }
    JobManager* jobs() const { return jobs_; }
    Scheduler* scheduler() const { return scheduler_; }
    Viewport* viewport() const { return viewport_; }

    // Opens a project; returns false (after telling the user) when it cannot.
    bool openProject(const QString& path);
    bool saveProjectAs(const QString& path);
    void newProject();
    // Every product the project asks for is shown (or failed) and no job runs.
    bool modelReady() const;
    // Batch mode (--grab): no modal dialog ever; errors go to stderr; a moved input is an error.
    void setBatchMode(bool on);
    bool batchMode() const { return batch_; }
    // Saves a screenshot of the whole window once a refined frame of the loaded project is shown,
    // then quits the application: exit code 0, or 1 as soon as a load or job fails, the
    // picture cannot be written, or `timeoutMs` passes first.
    void grabWhenReadyAndQuit(const QString& path, int timeoutMs = 120000);
    void resetLayout();
    // Scheduler::requestModel: loads in the background, commits to the document once loaded.
    void requestModel(const QString& text, const std::function<void(Project&)>& change);

    // Where dialogs would ask the user; tests replace them.
    std::function<QString(const QString& role, const QString& missingPath)> askForMovedFile;
    std::function<int(const QString& question)> askSaveDiscardCancel;  // QMessageBox::StandardButton

protected:
    void closeEvent(QCloseEvent* e) override;
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;

private:
    bool batch_ = false;
    void buildMenus();
    void buildDocks();
    void buildStatusBar();
    bool maybeSave();
    bool save();
    bool saveAs();
    void open();
    void updateTitle();
    void addRecent(const QString& path);
    void rebuildRecentMenu();
    void showError(const QString& message);

    Document* doc_;
    JobManager* jobs_;
    Scheduler* scheduler_;
    Viewport* viewport_;
    ModelPanel* modelPanel_ = nullptr;
    QMenu* recentMenu_ = nullptr;
    QMenu* viewMenu_ = nullptr;
    QLabel *fileLabel_, *sizeLabel_, *glLabel_, *jobLabel_, *modeLabel_;
    QByteArray defaultState_;
};

}  // namespace relievo::ui
