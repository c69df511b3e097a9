#include "ui/MainWindow.hpp"

#include "core/Error.hpp"
#include "core/image/AtomicFile.hpp"
#include "core/project/Project.hpp"
#include "ui/AlgorithmPanel.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/JobsPanel.hpp"
#include "ui/ModelPanel.hpp"
#include "ui/ProbePanel.hpp"
#include "ui/Scheduler.hpp"
#include "ui/StepsPanel.hpp"
#include "ui/Viewport.hpp"

#include <QAction>
#include <QApplication>
#include <QBuffer>
#include <QCloseEvent>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QSettings>
#include <QStatusBar>
#include <QTimer>
#include <QUndoStack>

#include <algorithm>
#include <cstdio>
#include <memory>

namespace relievo::ui {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), doc_(new Document(this)), jobs_(new JobManager(this)), scheduler_(new Scheduler(doc_, jobs_, this)) {
    setObjectName("RelievoMainWindow");
    setAcceptDrops(true);
    setDockNestingEnabled(true);
    viewport_ = new Viewport(doc_, scheduler_, this);
    setCentralWidget(viewport_);

    askForMovedFile = [this](const QString& role, const QString& missing) {
        QMessageBox::information(this, tr("Image not found"),
                                 tr("The project's %1 image was not found:\n%2\n\nPlease show where it is now.").arg(role, missing));
        return QFileDialog::getOpenFileName(this, tr("Where is %1?").arg(QFileInfo(missing).fileName()),
                                            QFileInfo(missing).absolutePath(), QStringLiteral("%1 (%1);;All files (*)").arg(QFileInfo(missing).fileName()));
    };
    askSaveDiscardCancel = [this](const QString& question) {
        return int(QMessageBox::warning(this, tr("Unsaved changes"), question,
                                        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save));
    };

    buildStatusBar();
    buildDocks();
    buildMenus();
    defaultState_ = saveState();

    connect(doc_, &Document::modifiedChanged, this, &MainWindow::updateTitle);
    connect(doc_, &Document::filePathChanged, this, &MainWindow::updateTitle);
    connect(scheduler_, &Scheduler::failed, this, &MainWindow::showError);
    connect(scheduler_, &Scheduler::requestEnded, this, [this](bool, bool cancelled) {
        if (cancelled && scheduler_->scene()) statusBar()->showMessage(tr("Loading stopped; showing the previous model"), 8000);
    });
    connect(scheduler_, &Scheduler::sceneChanged, this, [this] {
        if (const auto s = scheduler_->scene()) sizeLabel_->setText(tr("%1 × %2").arg(s->textures->depth.width).arg(s->textures->depth.height));
    });

    QSettings settings;
    restoreGeometry(settings.value("window/geometry").toByteArray());
    restoreState(settings.value("window/state").toByteArray());
    if (!settings.contains("window/geometry")) resize(1400, 900);

    doc_->reset(Project{}, QString());  // the demo scene
    updateTitle();
}

MainWindow::~MainWindow() {
    jobs_->cancelAll();
    jobs_->waitForAll();
}

bool MainWindow::modelReady() const { return scheduler_->scene() && scheduler_->ready(); }

void MainWindow::requestModel(const QString& text, const std::function<void(Project&)>& change) {
    scheduler_->requestModel(text, change);
}

void MainWindow::buildStatusBar() {
    fileLabel_ = new QLabel;
    sizeLabel_ = new QLabel;
    modeLabel_ = new QLabel;
    glLabel_ = new QLabel;
    jobLabel_ = new QLabel;
    statusBar()->addWidget(fileLabel_);
    statusBar()->addWidget(sizeLabel_);
    statusBar()->addWidget(modeLabel_);
    statusBar()->addPermanentWidget(jobLabel_);
    statusBar()->addPermanentWidget(glLabel_);
    connect(viewport_, &Viewport::glReady, this, [this](const QString& r) { glLabel_->setText(r); });
    connect(viewport_, &Viewport::renderError, this, [this](const QString& m) { statusBar()->showMessage(m, 10000); });
    connect(viewport_, &Viewport::lightModeChanged, this, [this](bool on) {
        modeLabel_->setText(on ? tr("Light mode: drag moves the light (L to leave)") : tr("Camera mode"));
    });
    modeLabel_->setText(tr("Camera mode"));
    auto jobSummary = [this] {
        const auto& all = jobs_->jobs();
        if (all.empty()) {
            jobLabel_->clear();
            return;
        }
        double sum = 0;
        for (const auto& [id, j] : all) sum += j.progress;
        jobLabel_->setText(tr("%n job(s) running, %1%", "", int(all.size())).arg(int(100 * sum / all.size())));
    };
    connect(jobs_, &JobManager::jobStarted, this, jobSummary);
    connect(jobs_, &JobManager::jobProgress, this, jobSummary);
    connect(jobs_, &JobManager::jobFinished, this, jobSummary);
}

void MainWindow::buildDocks() {
    auto dock = [this](QWidget* w, const QString& title, const char* name, Qt::DockWidgetArea area) {
        auto* d = new QDockWidget(title, this);
        d->setObjectName(name);
        d->setWidget(w);
        d->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable | QDockWidget::DockWidgetClosable);
        addDockWidget(area, d);
        return d;
    };
    modelPanel_ = new ModelPanel(doc_, scheduler_);
    auto* model = dock(modelPanel_, tr("Model"), "modelDock", Qt::LeftDockWidgetArea);
    auto* probe = dock(new ProbePanel(doc_, scheduler_), tr("Probe"), "probeDock", Qt::LeftDockWidgetArea);
    dock(new AlgorithmPanel(doc_), tr("Algorithm"), "algorithmDock", Qt::RightDockWidgetArea);
    dock(new StepsPanel(doc_), tr("Step parameters"), "stepsDock", Qt::RightDockWidgetArea);
    dock(new JobsPanel(jobs_), tr("Jobs"), "jobsDock", Qt::RightDockWidgetArea);
    tabifyDockWidget(model, probe);
    model->raise();
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(tr("&New"), QKeySequence::New, this, [this] {
        if (maybeSave()) newProject();
    });
    file->addAction(tr("&Open…"), QKeySequence::Open, this, &MainWindow::open);
    recentMenu_ = file->addMenu(tr("Open &Recent"));
    rebuildRecentMenu();
    file->addSeparator();
    file->addAction(tr("Open &Depth Map…"), this, [this] { modelPanel_->chooseDepth(); });
    file->addAction(tr("Open &Colour Map…"), this, [this] { modelPanel_->chooseColor(); });
    file->addSeparator();
    file->addAction(tr("&Save"), QKeySequence::Save, this, &MainWindow::save);
    file->addAction(tr("Save &As…"), QKeySequence::SaveAs, this, &MainWindow::saveAs);
    file->addSeparator();
    file->addAction(tr("&Quit"), QKeySequence::Quit, this, &QWidget::close);

    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    QAction* undo = doc_->undoStack()->createUndoAction(this, tr("&Undo"));
    undo->setShortcut(QKeySequence::Undo);
    QAction* redo = doc_->undoStack()->createRedoAction(this, tr("&Redo"));
    redo->setShortcut(QKeySequence::Redo);
    edit->addAction(undo);
    edit->addAction(redo);

    viewMenu_ = menuBar()->addMenu(tr("&View"));
    for (QDockWidget* d : findChildren<QDockWidget*>()) viewMenu_->addAction(d->toggleViewAction());
    viewMenu_->addSeparator();
    QAction* light = viewMenu_->addAction(tr("&Light Mode"));
    light->setCheckable(true);
    light->setShortcut(Qt::Key_L);
    connect(light, &QAction::toggled, viewport_, &Viewport::setLightMode);
    connect(viewport_, &Viewport::lightModeChanged, light, &QAction::setChecked);
    viewMenu_->addAction(tr("&Frame Model"), this, [this] { viewport_->frameModel(); });
    viewMenu_->addSeparator();
    viewMenu_->addAction(tr("&Reset Layout"), this, &MainWindow::resetLayout);

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&About Relievo"), this, [this] {
        QMessageBox::about(this, tr("About Relievo"),
                           tr("<b>Relievo</b> %1<br>Photogrammetry models with fine surface depth, relief-mapped in real time.")
                               .arg(QApplication::applicationVersion()));
    });
}

void MainWindow::resetLayout() {
    for (QDockWidget* d : findChildren<QDockWidget*>()) d->setFloating(false);
    restoreState(defaultState_);
    for (QDockWidget* d : findChildren<QDockWidget*>()) d->show();
}

void MainWindow::showError(const QString& message) {
    statusBar()->showMessage(message, 15000);
    if (!property("quietErrors").toBool()) QMessageBox::warning(this, tr("Relievo"), message);
    else fprintf(stderr, "relievo: %s\n", qPrintable(message));  // --grab and tests: say it on stderr
}

void MainWindow::updateTitle() {
    const QString path = doc_->filePath();
    const QString name = path.isEmpty() ? tr("Untitled") : QFileInfo(path).fileName();
    setWindowTitle(QStringLiteral("%1[*] — Relievo").arg(name));
    setWindowModified(doc_->isModified());
    fileLabel_->setText(path.isEmpty() ? tr("Unsaved project") : path);
}

void MainWindow::newProject() { doc_->reset(Project{}, QString()); }

bool MainWindow::maybeSave() {
    if (!doc_->isModified()) return true;
    const int answer = askSaveDiscardCancel(tr("The project has unsaved changes. Save them?"));
    if (answer == QMessageBox::Save) return save();
    return answer == QMessageBox::Discard;
}

void MainWindow::open() {
    if (!maybeSave()) return;
    const QString path = QFileDialog::getOpenFileName(this, tr("Open project"), QString(), tr("Relievo projects (*.relievo);;All files (*)"));
    if (!path.isEmpty()) openProject(path);
}

bool MainWindow::openProject(const QString& path) {
    Project project;
    try {
        project = loadProjectFile(QFileInfo(path).absoluteFilePath().toStdString());
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
        return false;
    }
    // Images that moved: ask where they are now rather than failing.
    bool relocated = false;
    for (const MissingInput& m : missingInputs(project)) {
        const QString found = askForMovedFile(QString::fromStdString(m.role), QString::fromStdString(m.path));
        if (found.isEmpty()) {
            showError(tr("'%1': its %2 image '%3' was not found").arg(path, QString::fromStdString(m.role), QString::fromStdString(m.path)));
            return false;
        }
        const std::string abs = QFileInfo(found).absoluteFilePath().toStdString();
        if (m.role == "depth") project.model.depthPath = abs;
        else if (m.role == "color") project.model.colorPath = abs;
        else if (m.role == "normals") project.model.normalsPath = abs;
        else if (m.role == "cone") project.model.conePath = abs;
        else if (m.role == "probe") project.probe.probePath = abs;
        else if (m.role == "light set") project.probe.lightSetPath = abs;
        else project.model.reliefPath = abs;
        relocated = true;
    }
    doc_->reset(project, QFileInfo(path).absoluteFilePath());
    if (relocated) doc_->markModified();  // the new locations are worth saving
    if (!property("quietErrors").toBool()) addRecent(QFileInfo(path).absoluteFilePath());  // not for --grab
    return true;
}

bool MainWindow::save() {
    if (doc_->filePath().isEmpty()) return saveAs();
    return saveProjectAs(doc_->filePath());
}

bool MainWindow::saveAs() {
    QString path = QFileDialog::getSaveFileName(this, tr("Save project"), doc_->filePath(), tr("Relievo projects (*.relievo)"));
    if (path.isEmpty()) return false;
    if (QFileInfo(path).suffix().isEmpty()) path += ".relievo";
    return saveProjectAs(path);
}

bool MainWindow::saveProjectAs(const QString& path) {
    const QString abs = QFileInfo(path).absoluteFilePath();
    try {
        saveProjectFile(doc_->project(), abs.toStdString());  // atomic: the old file stays until the new one is complete
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
        return false;
    }
    doc_->markSaved(abs);
    addRecent(abs);
    return true;
}

void MainWindow::addRecent(const QString& path) {
    QSettings settings;
    QStringList recent = settings.value("recentProjects").toStringList();
    recent.removeAll(path);
    recent.prepend(path);
    while (recent.size() > 10) recent.removeLast();
    settings.setValue("recentProjects", recent);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
    recentMenu_->clear();
    QStringList recent = QSettings().value("recentProjects").toStringList();
    recent.erase(std::remove_if(recent.begin(), recent.end(), [](const QString& p) { return !QFileInfo::exists(p); }),
                 recent.end());  // projects that are gone leave the list
    for (const QString& p : recent)
        recentMenu_->addAction(QFileInfo(p).fileName(), this, [this, p] {
            if (maybeSave()) openProject(p);
        })->setToolTip(p);
    recentMenu_->setEnabled(!recent.isEmpty());
}

void MainWindow::closeEvent(QCloseEvent* e) {
    if (!maybeSave()) {
        e->ignore();
        return;
    }
    QSettings settings;
    settings.setValue("window/geometry", saveGeometry());
    settings.setValue("window/state", saveState());
    jobs_->cancelAll();
    e->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
    if (e->mimeData()->hasUrls()) e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
    const QList<QUrl> urls = e->mimeData()->urls();
    if (urls.isEmpty() || !urls[0].isLocalFile()) return;
    const QString path = urls[0].toLocalFile();
    if (path.endsWith(".relievo", Qt::CaseInsensitive)) {
        if (maybeSave()) openProject(path);
    } else {
        // An image dropped on the window is a depth map, a second one its colour map: one request.
        modelPanel_->setFiles(path, urls.size() > 1 && urls[1].isLocalFile() ? urls[1].toLocalFile() : QString());
    }
    e->acceptProposedAction();
}

void MainWindow::setBatchMode(bool on) {
    batch_ = on;
    setProperty("quietErrors", on);
    if (on) {
        // Nobody is there to answer: a moved input fails the run (openProject says which).
        askForMovedFile = [](const QString&, const QString&) { return QString(); };
        askSaveDiscardCancel = [](const QString&) { return int(QMessageBox::Discard); };
    }
}

void MainWindow::grabWhenReadyAndQuit(const QString& path, int timeoutMs) {
    setBatchMode(true);
    auto* poll = new QTimer(this);
    auto started = std::make_shared<QElapsedTimer>();
    started->start();
    auto finished = std::make_shared<bool>(false);
    // A failed load or job ends the run at once: the picture would not show the project.
    connect(scheduler_, &Scheduler::failed, this, [poll, finished](const QString&) {
        if (*finished) return;
        *finished = true;
        poll->stop();
        fprintf(stderr, "relievo: --grab: giving up after the error above\n");
        QCoreApplication::exit(1);
    });
    // So does a frame that cannot be drawn (no GL 4.5, a shader or upload error).
    connect(viewport_, &Viewport::renderError, this, [poll, finished](const QString& message) {
        if (*finished) return;
        *finished = true;
        poll->stop();
        fprintf(stderr, "relievo: --grab: %s\n", qPrintable(message));
        QCoreApplication::exit(1);
    });
    connect(poll, &QTimer::timeout, this, [this, path, poll, started, timeoutMs, finished] {
        if (*finished) return;
        const bool timedOut = started->elapsed() > timeoutMs;
        if (!timedOut && (!modelReady() || jobs_->busy() || viewport_->glRenderer().isEmpty())) return;
        poll->stop();
        *finished = true;
        if (timedOut) {
            fprintf(stderr, "relievo: --grab: the project was not ready within %.1f s\n", timeoutMs / 1000.0);
            QCoreApplication::exit(1);
            return;
        }
        // Let the last job's bookkeeping settle (Jobs panel rows, status bar and info label
        // layouts) before the picture is taken.
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
        QCoreApplication::sendPostedEvents();
        viewport_->grabRefined();  // a refined frame first, then the whole window
        const QImage shot = grab().toImage();
        QByteArray png;
        QBuffer buffer(&png);
        bool written = !shot.isNull() && buffer.open(QIODevice::WriteOnly) && shot.save(&buffer, "PNG");
        try {
            if (written) writeFileAtomically(path.toStdString(), std::string(png.constData(), std::size_t(png.size())));
        } catch (const std::exception& e) {
            fprintf(stderr, "relievo: --grab: %s\n", e.what());
            written = false;
        }
        if (!written) {
            fprintf(stderr, "relievo: --grab: could not write '%s'\n", qPrintable(path));
            QCoreApplication::exit(1);
            return;
        }
        fprintf(stdout, "wrote %s\n", qPrintable(path));
        QCoreApplication::exit(0);
    });
    poll->start(100);
}

}  // namespace relievo::ui
