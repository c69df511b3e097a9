#include "ui/MainWindow.hpp"

#include "core/cones/ConeMapFile.hpp"
#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/image/NormalMap.hpp"
#include "core/lighting/Probe.hpp"
#include "core/project/Project.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/Panels.hpp"
#include "ui/Viewport.hpp"
#include "render/Renderer.hpp"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QSaveFile>
#include <QScreen>
#include <QSettings>
#include <QStatusBar>
#include <QTimer>
#include <QUndoStack>

#include <algorithm>
#include <cmath>

namespace relievo::ui {

namespace {

QImage greyThumb(const Image& depth) {
    const int step = std::max(1, std::max(depth.width, depth.height) / 128);
    QImage img(depth.width / step, depth.height / step, QImage::Format_Grayscale8);
    for (int y = 0; y < img.height(); ++y) {
        uchar* row = img.scanLine(y);
        for (int x = 0; x < img.width(); ++x) row[x] = uchar(std::lround((1.0f - depth.at(x * step, y * step)) * 255.0f));
    }
    return img;
}

QImage colourThumb(const Image& rgba) {
    if (rgba.empty()) return {};
    const int step = std::max(1, std::max(rgba.width, rgba.height) / 128);
    QImage img(rgba.width / step, rgba.height / step, QImage::Format_RGB32);
    auto enc = [](float c) {
        c = std::clamp(c, 0.0f, 1.0f);
        c = c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
        return int(std::lround(c * 255.0f));
    };
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const int sx = x * step, sy = y * step;
            if (rgba.at(sx, sy, 3) < 0.5f) img.setPixel(x, y, qRgb(255, 0, 255));  // no data
            else img.setPixel(x, y, qRgb(enc(rgba.at(sx, sy, 0)), enc(rgba.at(sx, sy, 1)), enc(rgba.at(sx, sy, 2))));
        }
    return img;
}

LoadedModel loadModelFor(const Project& project, Progress& progress) {
    LoadedModel m;
    m.inputs = loadReliefInputs(reliefInputOptions(project), &progress);
    const Image& d = m.inputs.depth;
    const auto [lo, hi] = std::minmax_element(d.pixels.begin(), d.pixels.end());
    QString bits;
    if (!project.model.demo && !project.model.depthPath.empty()) {
        try {
            const ImageInfo info = probeImage(project.model.depthPath);
            bits = info.isFloat ? QObject::tr("%1-bit float").arg(info.bitsPerChannel)
                                : QObject::tr("%1-bit").arg(info.bitsPerChannel);
        } catch (const Error&) {
        }
    } else {
        bits = QObject::tr("procedural");
    }
    m.info = QObject::tr("%1 × %2, %3, depth %4 … %5").arg(d.width).arg(d.height).arg(bits).arg(*lo, 0, 'f', 3).arg(*hi, 0, 'f', 3);
    for (const std::string& w : m.inputs.warnings) m.info += "\n⚠ " + QString::fromStdString(w);
    m.depthThumb = greyThumb(d);
    m.colorThumb = colourThumb(m.inputs.color);
    if (!project.model.conePath.empty()) {
        ConeMapFile f = readConeMapFile(project.model.conePath);
        if (f.sourceHash != hashDepth(d))
            throw Error("'" + project.model.conePath + "': this cone map was made from another depth map");
        if (f.tiling != project.render.tiling)
            throw Error("'" + project.model.conePath + "': this cone map was made " +
                        (f.tiling ? "for a tiling texture" : "for a non-tiling texture") + ", unlike the model");
        m.cone = std::move(f.cone);
        m.coneKind = f.kind;
    }
    return m;
}

Project demoProject() { return Project{}; }

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent), doc_(new Document(this)), jobs_(new JobManager(this)) {
    setObjectName("RelievoMainWindow");
    setAcceptDrops(true);
    setDockNestingEnabled(true);
    viewport_ = new Viewport(doc_, this);
    setCentralWidget(viewport_);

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

    buildDocks();
    buildMenus();
    defaultState_ = saveState();

    connect(doc_, &Document::modelChanged, this, &MainWindow::loadModel);
    connect(doc_, &Document::changed, this, &MainWindow::ensureConeMaps);
    connect(doc_, &Document::changed, this, &MainWindow::updateEnvironment);
    connect(doc_, &Document::modifiedChanged, this, &MainWindow::updateTitle);
    connect(doc_, &Document::filePathChanged, this, &MainWindow::updateTitle);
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
    connect(jobs_, &JobManager::jobFinished, this, [this](int id, const QString&, bool ok) {
        if (id == normalsJob_) normalsJob_ = 0;
        if (id == environmentJob_) {
            environmentJob_ = 0;
            if (!ok) environmentApplied_ = false;
        }
        for (int& cone : coneJob_)  // one handler for all cone jobs (not one connection per job)
            if (cone == id) cone = 0;
        if (id != loadJob_) return;
        loadJob_ = 0;
        pendingModel_.reset();
        if (!ok) {
            modelReady_ = shown_ != nullptr;  // cancelled: the previous model stays on screen
            modelPanel_->refresh();           // and the panel shows the document again
            if (shown_) statusBar()->showMessage(tr("Loading stopped; showing the previous model"), 8000);
        }
    });
    connect(jobs_, &JobManager::jobStarted, this, jobSummary);
    connect(jobs_, &JobManager::jobProgress, this, jobSummary);
    connect(jobs_, &JobManager::jobFinished, this, jobSummary);

    QSettings settings;
    restoreGeometry(settings.value("window/geometry").toByteArray());
    restoreState(settings.value("window/state").toByteArray());
    if (!settings.contains("window/geometry")) resize(1400, 900);

    doc_->reset(demoProject(), QString());
    updateTitle();
}

MainWindow::~MainWindow() {
    jobs_->cancelAll();
    jobs_->waitForAll();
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
    modelPanel_ = new ModelPanel(doc_, [this](const QString& text, const std::function<void(Project&)>& change) {
        requestModel(text, change);
    });
    auto* model = dock(modelPanel_, tr("Model"), "modelDock", Qt::LeftDockWidgetArea);
    probePanel_ = new ProbePanel(doc_);
    auto* probe = dock(probePanel_, tr("Probe"), "probeDock", Qt::LeftDockWidgetArea);
    auto* algorithm = dock(new AlgorithmPanel(doc_), tr("Algorithm"), "algorithmDock", Qt::RightDockWidgetArea);
    auto* steps = dock(new StepsPanel(doc_), tr("Step parameters"), "stepsDock", Qt::RightDockWidgetArea);
    auto* jobsDock = dock(new JobsPanel(jobs_), tr("Jobs"), "jobsDock", Qt::RightDockWidgetArea);
    tabifyDockWidget(model, probe);
    model->raise();
    Q_UNUSED(algorithm);
    Q_UNUSED(steps);
    Q_UNUSED(jobsDock);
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

QImage coneThumb(const Image& cone) {
    const int step = std::max(1, std::max(cone.width, cone.height) / 128);
    QImage img(cone.width / step, cone.height / step, QImage::Format_Grayscale8);
    float peak = 1e-6f;
    for (float c : cone.pixels) peak = std::max(peak, c);
    for (int y = 0; y < img.height(); ++y) {
        uchar* row = img.scanLine(y);
        for (int x = 0; x < img.width(); ++x) row[x] = uchar(std::lround(std::sqrt(cone.at(x * step, y * step) / peak) * 255.0f));
    }
    return img;
}

namespace {
struct EnvironmentResult {
    std::shared_ptr<const LightSet> lights;
    SH9 sh;
    std::shared_ptr<const Image> probe;
    QImage overlay;
    QString info;
};

EnvironmentResult computeEnvironment(const ProbeInputs& in, Progress& progress) {
    EnvironmentResult r;
    QStringList notes;
    Image probe;
    if (in.demoSky) {
        SkyParameters sp;
        sp.sunAzimuth = in.sunAzimuth, sp.sunElevation = in.sunElevation, sp.turbidity = in.turbidity;
        probe = makeSkyProbe(2 * demoSkyHeight, demoSkyHeight, sp);
        notes << QObject::tr("demo sky, sun at %1°, %2°").arg(in.sunAzimuth, 0, 'f', 0).arg(in.sunElevation, 0, 'f', 0);
    } else if (!in.probePath.empty()) {
        Probe p = loadProbe(in.probePath);
        for (const auto& w : p.warnings) notes << QString::fromStdString(w);
        probe = std::move(p.radiance);
        notes << QObject::tr("%1 × %2 probe").arg(probe.width).arg(probe.height);
    }
    step(&progress, 0.3);
    MedianCutResult cut;
    if (!in.lightSetPath.empty()) {
        cut.lights = loadLightSetFile(in.lightSetPath);
        notes << QObject::tr("%n saved light(s)", "", int(cut.lights.lights.size()));
    } else if (!probe.empty()) {
        cut = medianCut(probe, std::min<int>(in.lightCount, int(probe.pixels.size() / 3)), &progress);
        notes << QObject::tr("%n median-cut light(s)", "", int(cut.lights.lights.size()));
    }
    r.lights = std::make_shared<const LightSet>(std::move(cut.lights));
    if (probe.empty()) r.sh = projectSH9(*r.lights);  // a saved light set alone still has an SH9
    if (!probe.empty()) {
        r.sh = projectSH9(probe);
        const Image overlay = medianCutOverlay(probe, cut, in.previewExposure);
        QImage img(overlay.width, overlay.height, QImage::Format_RGB888);
        for (int y = 0; y < overlay.height; ++y) {
            uchar* row = img.scanLine(y);
            for (int x = 0; x < overlay.width; ++x)
                for (int c = 0; c < 3; ++c) row[x * 3 + c] = uchar(std::lround(std::clamp(overlay.at(x, y, c), 0.0f, 1.0f) * 255.0f));
        }
        r.overlay = img.width() > 1024 ? img.scaledToWidth(1024, Qt::SmoothTransformation) : img;
        const glm::dvec3 total = probeIntegral(probe);
        notes << QObject::tr("integral %1 %2 %3").arg(total.x, 0, 'g', 4).arg(total.y, 0, 'g', 4).arg(total.z, 0, 'g', 4);
        r.probe = std::make_shared<const Image>(std::move(probe));
    }
    r.info = notes.join("\n");
    return r;
}
}  // namespace

void MainWindow::updateEnvironment() {
    const ProbeInputs in = doc_->project().probe;
    // The markers are a view toggle (the viewport reads them from the project): no new median cut.
    auto sameSource = [](ProbeInputs a, ProbeInputs b) {
        a.markers = b.markers = false;
        return a == b;
    };
    if (environmentApplied_ && sameSource(in, appliedProbe_)) return;
    if (environmentJob_) jobs_->cancel(environmentJob_);
    appliedProbe_ = in;
    environmentApplied_ = true;
    if (!in.hasSource()) {
        viewport_->setEnvironment(nullptr, SH9{});
        probePanel_->setPreview(nullptr, QImage(), QString());
        return;
    }
    environmentJob_ = jobs_->start<EnvironmentResult>(
        tr("Median cut (%n light(s))", "", in.lightCount), [in](Progress& p) { return computeEnvironment(in, p); },
        [this](EnvironmentResult r) {
            environmentJob_ = 0;
            viewport_->setEnvironment(r.lights, r.sh, r.probe);
            probePanel_->setPreview(r.probe, r.overlay, r.info);
        },
        [this](const QString& message) {
            // Not retried on every later change (a camera drag emits one per mouse move, and each
            // failure would raise the same message box again): a change of the probe inputs retries.
            environmentJob_ = 0;
            viewport_->setEnvironment(nullptr, SH9{});  // not the previous probe's lights
            probePanel_->setPreview(nullptr, QImage(), QString());
            showError(message);
        });
}

void MainWindow::cancelConeJobs() {
    for (int& id : coneJob_) {
        if (id) jobs_->cancel(id);
        id = 0;
    }
}

void MainWindow::ensureConeMaps() {
    if (!shown_) return;
    const Project& p = doc_->project();
    bool need[2] = {false, false};
    for (Method m : {p.render.method, p.splitMethod}) {
        if (m == p.splitMethod && !p.splitView && m != p.render.method) continue;
        if (!methodUsesConeMap(m)) continue;
        need[methodNeedsRelaxedCones(m) ? 0 : 1] = true;
    }
    for (int k = 0; k < 2; ++k) {
        const ConeKind kind = k == 0 ? ConeKind::Relaxed : ConeKind::Conservative;
        if (!need[k] || viewport_->hasConeMap(kind) || coneJob_[k]) continue;
        // An exported relaxed map serves a conservative request only if it is conservative.
        ConeMapOptions o;
        o.kind = kind;
        o.tiling = shownFor_.render.tiling;
        const std::shared_ptr<const render::SceneTextures> base = shown_;
        coneJob_[k] = jobs_->start<Image>(
            tr("Cone map (%1)").arg(coneKindName(kind)),
            [base, o](Progress& progress) {
                ConeCache cache;
                return coneMapFor(base->depth, o, &cache, &progress);
            },
            [this, base, o, k](Image cone) {
                coneJob_[k] = 0;
                if (base != shown_) return;  // the model changed meanwhile
                if (o.kind == ConeKind::Relaxed || !viewport_->hasConeMap(ConeKind::Relaxed)) modelPanel_->setConeThumb(coneThumb(cone));
                viewport_->setConeMap(std::move(cone), o.kind);
                const std::string key = ConeCache().key(base->depth, o);
                doc_->setDerived([&](Project& q) {
                    (o.kind == ConeKind::Relaxed ? q.relaxedConeKey : q.conservativeConeKey) = key;
                });
            },
            [this, k](const QString& message) {
                coneJob_[k] = 0;
                showError(message);
            });
    }
}

void MainWindow::showModel(LoadedModel m, const Project& source) {
    cancelConeJobs();
    modelPanel_->setConeThumb(m.cone.empty() ? QImage() : coneThumb(m.cone));
    // Moved, never copied: a model can be gigabytes.
    shown_ = std::make_shared<const render::SceneTextures>(std::move(m.inputs.depth), std::move(m.inputs.normals),
                                                           std::move(m.inputs.color), std::move(m.cone), m.coneKind);
    shownFor_ = source;
    viewport_->setScene(shown_);
    modelPanel_->setLoaded(m.depthThumb, m.colorThumb, m.info);
    sizeLabel_->setText(tr("%1 × %2").arg(shown_->depth.width).arg(shown_->depth.height));
    modelReady_ = true;
    ensureConeMaps();
}

void MainWindow::requestModel(const QString& text, const std::function<void(Project&)>& change) {
    Project candidate = doc_->project();
    if (pendingModel_) candidate.model = *pendingModel_;  // build on the load in flight
    change(candidate);
    if (pendingModel_ && candidate.model == *pendingModel_) return;  // that is being loaded already
    if (pendingModel_) {  // superseded
        jobs_->cancel(loadJob_);
        loadJob_ = 0;
        pendingModel_.reset();
    }
    if (candidate.model == doc_->project().model) {  // back to what the document has
        modelPanel_->refresh();
        return;
    }
    if (loadJob_) jobs_->cancel(loadJob_);
    if (normalsJob_) jobs_->cancel(normalsJob_);
    pendingModel_ = candidate.model;
    loadJob_ = jobs_->start<LoadedModel>(
        tr("Load model"), [candidate](Progress& p) { return loadModelFor(candidate, p); },
        [this, candidate, text](LoadedModel m) {
            loadJob_ = 0;
            pendingModel_.reset();
            showModel(std::move(m), candidate);
            const ModelInputs inputs = candidate.model;
            doc_->edit(text, [inputs](Project& p) { p.model = inputs; });  // already loaded: no reload
        },
        [this](const QString& message) {
            loadJob_ = 0;
            pendingModel_.reset();
            modelPanel_->refresh();
            showError(message);
        });
}

void MainWindow::loadModel() {
    const Project project = doc_->project();
    if (shown_ && project.model == shownFor_.model) {
        if (project.render.depthScale == shownFor_.render.depthScale && project.render.tiling == shownFor_.render.tiling) return;
        if (!project.model.normalsPath.empty() || !project.model.reliefPath.empty()) {
            shownFor_ = project;  // supplied normals do not depend on the depth scale
            return;
        }
        // Same images, new depth scale or tiling: only the normal map changes. A model request
        // in flight recomputes them itself when it lands (its commit comes back here).
        if (pendingModel_) return;
        if (normalsJob_) jobs_->cancel(normalsJob_);
        using Scene = std::shared_ptr<const render::SceneTextures>;
        const Scene base = shown_;
        normalsJob_ = jobs_->start<Scene>(
            tr("Compute normals"),
            [base, project](Progress& p) -> Scene {
                Image normals = computeNormals(base->depth, project.render.depthScale, project.render.tiling, &p);
                return std::make_shared<const render::SceneTextures>(base->depth, std::move(normals), base->color);  // copies on the pool
            },
            [this, project](Scene updated) {
                normalsJob_ = 0;
                cancelConeJobs();  // tiling changes the cones too
                shown_ = updated;
                shownFor_ = project;
                viewport_->setScene(std::move(updated));
                modelPanel_->setConeThumb(QImage());
                ensureConeMaps();
            },
            [this](const QString& message) {
                normalsJob_ = 0;
                showError(message);
            });
        return;
    }
    if (loadJob_) jobs_->cancel(loadJob_);
    if (normalsJob_) jobs_->cancel(normalsJob_);
    pendingModel_.reset();
    modelReady_ = false;
    loadJob_ = jobs_->start<LoadedModel>(
        tr("Load model"), [project](Progress& p) { return loadModelFor(project, p); },
        [this, project](LoadedModel m) {
            loadJob_ = 0;
            showModel(std::move(m), project);
        },
        [this](const QString& message) {
            loadJob_ = 0;
            modelReady_ = shown_ != nullptr;  // the previous model stays on screen
            showError(message);
        });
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

void MainWindow::newProject() { doc_->reset(demoProject(), QString()); }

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
    const std::string text = projectToJson(doc_->project(), abs.toStdString());
    QSaveFile file(abs);  // atomic: the old file stays until the new one is complete
    if (!file.open(QIODevice::WriteOnly) || file.write(text.data(), qint64(text.size())) != qint64(text.size()) || !file.commit()) {
        showError(tr("'%1': could not save (%2)").arg(abs, file.errorString()));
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

void MainWindow::grabWhenReadyAndQuit(const QString& path) {
    setProperty("quietErrors", true);
    auto* poll = new QTimer(this);
    auto* started = new QElapsedTimer;
    started->start();
    connect(poll, &QTimer::timeout, this, [this, path, poll, started] {
        const bool timedOut = started->elapsed() > 120000;
        if (!timedOut && (!modelReady_ || jobs_->busy())) return;
        poll->stop();
        delete started;
        if (timedOut) {
            fprintf(stderr, "relievo: --grab: the model did not load in time\n");
            QCoreApplication::exit(1);
            return;
        }
        // Let the last job's bookkeeping settle (Jobs panel rows, status bar and info label
        // layouts) before the picture is taken.
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
        QCoreApplication::sendPostedEvents();
        viewport_->grabRefined();  // a refined frame first, then the whole window
        const QImage shot = grab().toImage();
        QSaveFile out(path);
        if (shot.isNull() || !out.open(QIODevice::WriteOnly) || !shot.save(&out, "PNG") || !out.commit()) {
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
