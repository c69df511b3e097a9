#include "ui/ModelPanel.hpp"

#include "core/cones/ConeMap.hpp"
#include "ui/Document.hpp"
#include "ui/FileDropEdit.hpp"
#include "ui/ParameterControls.hpp"
#include "ui/Scheduler.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QSpinBox>
#include <QFutureWatcher>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QRegularExpression>
#include <QSignalBlocker>
#include <QToolButton>
#include <QtConcurrent>

namespace relievo::ui {

namespace {

QPixmap thumb(const QImage& img) { return QPixmap::fromImage(img.scaled(72, 72, Qt::KeepAspectRatio, Qt::SmoothTransformation)); }

// "RGBA, 8-bit, 1024 × 1024 (targa)"
QString layoutText(const ImageInfo& info) {
    QStringList names;
    bool letters = true;
    for (int c = 0; c < info.channels; ++c) {
        const QString n = c < int(info.channelNames.size()) ? QString::fromStdString(info.channelNames[std::size_t(c)]) : QString();
        letters = letters && n.size() == 1;
        names << n;
    }
    QString channels;
    if (letters) channels = names.join(QString());
    else if (names.join(QString()).isEmpty()) channels = ModelPanel::tr("%n channel(s)", "", info.channels);
    else channels = names.join(QStringLiteral(", "));
    const QString bits = info.isFloat ? ModelPanel::tr("%1-bit float").arg(info.bitsPerChannel)
                                      : ModelPanel::tr("%1-bit").arg(info.bitsPerChannel);
    QString text = QStringLiteral("%1, %2, %3 × %4").arg(channels, bits).arg(info.width).arg(info.height);
    if (!info.formatName.empty()) text += QStringLiteral(" (%1)").arg(QString::fromStdString(info.formatName));
    return text;
}

}  // namespace

std::pair<QString, QString> depthAndColour(const QStringList& files) {
    if (files.isEmpty()) return {};
    if (files.size() == 1) return {files[0], QString()};
    static const QRegularExpression colourName(QStringLiteral("colou?r|albedo|diffuse|basecolou?r|rgb"),
                                               QRegularExpression::CaseInsensitiveOption);
    static const QRegularExpression depthName(QStringLiteral("depth|height|disp"), QRegularExpression::CaseInsensitiveOption);
    auto says = [](const QRegularExpression& re, const QString& f) { return re.match(QFileInfo(f).completeBaseName()).hasMatch(); };
    const QString a = files[0], b = files[1];
    if ((says(colourName, a) && !says(colourName, b)) || (says(depthName, b) && !says(depthName, a))) return {b, a};
    return {a, b};
}

ModelPanel::ModelPanel(Document* doc, Scheduler* scheduler, QWidget* parent)
    : QWidget(parent), doc_(doc), scheduler_(scheduler), controls_(new ParameterControls(doc, this)) {
    askForFiles = [this](const QString& title, const QString& filter, bool several) {
        if (several) return QFileDialog::getOpenFileNames(this, title, QString(), filter);
        const QString f = QFileDialog::getOpenFileName(this, title, QString(), filter);
        return f.isEmpty() ? QStringList() : QStringList{f};
    };

    auto* form = new QFormLayout;
    auto row = [&](FileDropEdit*& edit, QToolButton*& clear, const char* name, const QString& tip, void (ModelPanel::*choose)(),
                   void (ModelPanel::*clearIt)()) {
        auto* box = new QHBoxLayout;
        edit = new FileDropEdit;
        edit->setObjectName(QStringLiteral("%1Edit").arg(QLatin1String(name)));
        edit->setToolTip(tip);
        auto* browse = new QToolButton;
        browse->setText(QStringLiteral("…"));
        browse->setToolTip(tr("Choose a file"));
        clear = new QToolButton;
        clear->setObjectName(QStringLiteral("%1Clear").arg(QLatin1String(name)));
        clear->setText(QStringLiteral("×"));
        clear->setToolTip(tr("Clear (undoable)"));
        box->addWidget(edit);
        box->addWidget(browse);
        box->addWidget(clear);
        connect(browse, &QToolButton::clicked, this, choose);
        connect(clear, &QToolButton::clicked, this, clearIt);
        connect(edit, &FileDropEdit::dropRefused, this, [this](const QString& m) {
            showNotice(m);
            emit message(m);
        });
        return box;
    };
    form->addRow(tr("Depth map"), row(depth_, clearDepth_, "depth",
                                      tr("0 = top surface, 1 = deepest point; drop a depth map, or a depth map with its colour map"),
                                      &ModelPanel::chooseDepth, &ModelPanel::clearDepth));
    depth_->setMaxFiles(2);

    auto* channelRow = new QHBoxLayout;
    channel_ = new QComboBox;
    channel_->setObjectName(QStringLiteral("channelBox"));
    channel_->setToolTip(tr("The channel of the depth file that holds depth (heights in alpha: A)"));
    layout_ = new QLabel;
    layout_->setObjectName(QStringLiteral("channelLayout"));
    layout_->setWordWrap(true);
    layout_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    channelRow->addWidget(channel_);
    channelRow->addWidget(layout_, 1);
    form->addRow(tr("Channel"), channelRow);

    form->addRow(tr("Colour map"), row(color_, clearColor_, "color", tr("Albedo; pure yellow marks pixels with no data"),
                                       &ModelPanel::chooseColor, &ModelPanel::clearColor));
    form->addRow(tr("Cone map"), row(cone_, clearCone_, "cone",
                                     tr("An exported cone map (relievo-cli conemap); otherwise computed when a cone method is chosen"),
                                     &ModelPanel::chooseConeMap, &ModelPanel::clearConeMap));
    auto* coneRow = new QHBoxLayout;
    coneState_ = new QLabel;
    coneState_->setObjectName(QStringLiteral("coneState"));
    coneState_->setWordWrap(true);
    computeCones_ = new QPushButton(tr("Compute"));
    computeCones_->setObjectName(QStringLiteral("computeCones"));
    computeCones_->setToolTip(tr("Compute the cone maps that were cancelled or failed"));
    coneRow->addWidget(coneState_, 1);
    coneRow->addWidget(computeCones_);
    form->addRow(QString(), coneRow);

    // The macrostructure: the surface the relief is drawn on (the plane unless a model is named).
    auto* macroBox = new QGroupBox(tr("Macrostructure"));
    macroBox->setObjectName(QStringLiteral("macroGroup"));
    macroBox->setToolTip(tr("The surface the relief is drawn on: the plane, or a model whose uv layout the maps above follow"));
    auto* macroForm = new QFormLayout(macroBox);
    macroForm->addRow(tr("Geometry image"),
                      row(geometry_, clearGeometry_, "geometry",
                          tr("A geometry image (float EXR or TIFF, RGB = x, y, z per pixel; alpha 0 or NaN = hole); "
                             "the depth and colour maps must have its size"),
                          &ModelPanel::chooseGeometry, &ModelPanel::clearMacro));
    macroForm->addRow(tr("Mesh"), row(mesh_, clearMesh_, "mesh",
                                      tr("A textured mesh (OBJ, PLY, glTF or GLB) with uv coordinates; the maps follow its uv layout"),
                                      &ModelPanel::chooseMesh, &ModelPanel::clearMacro));
    {
        QSpinBox* size = controls_->integer(Param::TriangleSize);
        size->setObjectName(QStringLiteral("triangleSizeBox"));
        size->setToolTip(tr("Geometry images: a vertex every this many pixels (smaller: more triangles). Not used for meshes."));
        triangleSize_ = size;
        QDoubleSpinBox* error = controls_->real(Param::AdaptiveError);
        error->setObjectName(QStringLiteral("adaptiveErrorBox"));
        error->setSpecialValueText(tr("off"));
        error->setToolTip(tr("Merges flat regions while the surface moves less than this (world units); 0 = off: "
                             "the full grid, or the mesh as imported"));
        adaptiveError_ = error;
        macroForm->addRow(parameterLabel(Param::TriangleSize), size);
        macroForm->addRow(parameterLabel(Param::AdaptiveError), error);
    }
    macroInfo_ = new QLabel;
    macroInfo_->setObjectName(QStringLiteral("macroInfo"));
    macroInfo_->setWordWrap(true);
    macroInfo_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    macroInfo_->setToolTip(tr("Triangles of the mesh drawn (and of the full grid or the imported mesh), hole pixels"));
    macroForm->addRow(tr("Mesh"), macroInfo_);
    form->addRow(macroBox);
    geometry_->setPlaceholderText(tr("the plane; drop a geometry image here"));
    mesh_->setPlaceholderText(tr("drop a mesh here (OBJ, PLY, glTF)"));
    connect(geometry_, &FileDropEdit::fileDropped, this, &ModelPanel::setGeometryFile);
    connect(mesh_, &FileDropEdit::fileDropped, this, &ModelPanel::setMeshFile);

    notice_ = new QLabel;
    notice_->setObjectName(QStringLiteral("modelNotice"));
    notice_->setWordWrap(true);
    notice_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    notice_->setStyleSheet(QStringLiteral("color: #c0392b"));
    notice_->hide();
    form->addRow(notice_);

    connect(cone_, &FileDropEdit::fileDropped, this, [this](const QString& f) {
        const std::string abs = QFileInfo(f).absoluteFilePath().toStdString();
        scheduler_->requestModel(tr("Open cone map"), [abs](Project& p) { p.model.conePath = abs; });
    });
    connect(depth_, &FileDropEdit::filesDropped, this, &ModelPanel::takeDrop);
    connect(color_, &FileDropEdit::fileDropped, this, &ModelPanel::setColorFile);
    connect(channel_, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (i >= 0) setChannel(channel_->itemData(i).toString());
    });
    connect(computeCones_, &QPushButton::clicked, this, [this] {
        for (ConeKind k : {ConeKind::Relaxed, ConeKind::Conservative}) {
            const ProductState s = scheduler_->coneState(k);
            if (s == ProductState::Cancelled || s == ProductState::Failed) scheduler_->compute(coneJob(k));
        }
    });

    auto* demo = new QPushButton(tr("Use the demo wall"));
    connect(demo, &QPushButton::clicked, this, [this] {
        scheduler_->requestModel(tr("Use demo scene"), [](Project& p) { p.model = ModelInputs{}; });
    });
    demo->setToolTip(tr("Back to the procedural brick wall"));
    form->addRow(QString(), demo);
    invert_ = new QCheckBox(tr("Invert (white is high)"));
    normalise_ = new QCheckBox(tr("Normalise min..max to 0..1"));
    invert_->setObjectName(QStringLiteral("invertBox"));
    normalise_->setObjectName(QStringLiteral("normaliseBox"));
    invert_->setToolTip(tr("For height maps where white is high (depth 0 is the top surface otherwise)"));
    normalise_->setToolTip(tr("Stretch the file's range to 0…1 (otherwise values outside 0…1 are clamped)"));
    QDoubleSpinBox* depthScale = controls_->real(Param::DepthScale);
    depthScale->setToolTip(tr("Depth of the relief volume in plane widths"));
    form->addRow(QString(), invert_);
    form->addRow(QString(), normalise_);
    form->addRow(tr("Depth scale"), depthScale);
    form->addRow(QString(), controls_->check(Param::Tiling, tr("Tiling texture")));
    info_ = new QLabel;
    info_->setWordWrap(true);
    info_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    form->addRow(tr("Image"), info_);
    auto* thumbs = new QHBoxLayout;
    depthThumb_ = new QLabel;
    colorThumb_ = new QLabel;
    coneThumb_ = new QLabel;
    depthThumb_->setToolTip(tr("Depth (white = high)"));
    colorThumb_->setToolTip(tr("Colour"));
    coneThumb_->setToolTip(tr("Cone map (square root of the ratio; white = wide)"));
    for (QLabel* l : {depthThumb_, colorThumb_, coneThumb_}) {
        l->setFixedSize(72, 72);
        l->setAlignment(Qt::AlignCenter);
        l->setFrameShape(QFrame::StyledPanel);
        thumbs->addWidget(l);
    }
    thumbs->addStretch();
    form->addRow(QString(), thumbs);
    setLayout(form);

    // Invert and normalise change how the images are read: a model request, not a plain edit.
    connect(invert_, &QCheckBox::toggled, this, [this](bool on) {
        scheduler_->requestModel(on ? tr("Invert depth") : tr("Do not invert depth"), [on](Project& p) { p.model.invert = on; });
    });
    connect(normalise_, &QCheckBox::toggled, this, [this](bool on) {
        scheduler_->requestModel(tr("Normalise depth"), [on](Project& p) { p.model.normalise = on; });
    });
    controls_->onChange({Param::ModelDemo, Param::DepthPath, Param::ColorPath, Param::ConePath, Param::Invert, Param::Normalise,
                         Param::Channel, Param::DemoModel, Param::GeometryPath, Param::MeshPath},
                        [this] { showInputs(); });
    connect(scheduler_, &Scheduler::macroChanged, this, &ModelPanel::useMeshTexture);
    connect(scheduler_, &Scheduler::modelChanged, this, &ModelPanel::useMeshTexture);
    connect(scheduler_, &Scheduler::macroChanged, this, &ModelPanel::showMacro);
    connect(scheduler_, &Scheduler::productStateChanged, this, &ModelPanel::showMacro);
    connect(doc_, &Document::changed, this, [this](const ChangeSet& c) {
        if (!c.touches(Product::Macro)) return;
        showMacro();
        // A mesh built before (held by the scheduler) is current again at once, without landing:
        // its texture is offered after this edit (not inside it).
        QMetaObject::invokeMethod(this, &ModelPanel::useMeshTexture, Qt::QueuedConnection);
    });
    connect(scheduler_, &Scheduler::requestFailed, this, [this](const QString& m) { showNotice(tr("Not loaded: %1").arg(m)); });
    // A request that did not reach the document: show the document's values again (and the
    // channels of the file that failed, for a colour image to be read by one channel).
    connect(scheduler_, &Scheduler::requestEnded, this, [this](bool committed) {
        if (committed) showNotice(QString());
        else controls_->refreshAll();
        showInputs();
    });
    connect(scheduler_, &Scheduler::modelChanged, this, &ModelPanel::showModel);
    connect(scheduler_, &Scheduler::conesChanged, this, &ModelPanel::showCones);
    connect(scheduler_, &Scheduler::sceneChanged, this, &ModelPanel::showCones);
    connect(scheduler_, &Scheduler::productStateChanged, this, &ModelPanel::showCones);
    // Which cone maps are needed follows the methods shown (a camera move changes nothing here).
    connect(doc_, &Document::changed, this, [this](const ChangeSet& c) {
        if (c.touches(Product::Cones)) showCones();
    });
    controls_->refreshAll();
    showModel();
    showCones();
    showMacro();
}

void ModelPanel::showInputs() {
    const ModelInputs& m = doc_->project().model;
    const QSignalBlocker b1(invert_), b2(normalise_);
    const QString procedural = m.demoModel ? tr("(demo model)") : tr("(demo wall)");
    depth_->setText(m.demo || m.demoModel ? procedural : QString::fromStdString(m.depthPath));
    color_->setText(m.demo || m.demoModel ? procedural : QString::fromStdString(m.colorPath));
    geometry_->setText(m.demoModel ? tr("(demo model)") : QString::fromStdString(m.geometryPath));
    mesh_->setText(m.demoModel || !m.geometryPath.empty() ? QString() : QString::fromStdString(m.meshPath));
    clearGeometry_->setEnabled(m.demoModel || !m.geometryPath.empty());
    clearMesh_->setEnabled(!m.meshPath.empty());
    triangleSize_->setEnabled(m.demoModel || !m.geometryPath.empty());  // meshes have no grid
    adaptiveError_->setEnabled(m.hasMacro());
    cone_->setText(QString::fromStdString(m.conePath));
    clearDepth_->setEnabled(!m.demo);  // the demo model's: back to the demo wall
    clearColor_->setEnabled(!m.demo && !m.colorPath.empty());
    clearCone_->setEnabled(!m.conePath.empty());
    invert_->setChecked(m.invert);
    normalise_->setChecked(m.normalise);
    probeChannelFile();
}

QString ModelPanel::channelFile() const {
    if (const auto& f = scheduler_->failedRequest(); f && !f->demo && !f->depthPath.empty()) return QString::fromStdString(f->depthPath);
    const ModelInputs& m = doc_->project().model;
    return m.demo ? QString() : QString::fromStdString(m.depthPath);
}

QString ModelPanel::notice() const { return notice_->text(); }

void ModelPanel::showNotice(const QString& text) {
    notice_->setText(text);
    notice_->setVisible(!text.isEmpty());
}

// Reads the header of the channel box's file on the pool (a file on a slow disk must not stop
// the window), then lists its channels.
void ModelPanel::probeChannelFile() {
    const QString path = channelFile();
    const int generation = ++probeGeneration_;
    if (path.isEmpty()) {
        probe_ = Probe{};
        showChannels();
        return;
    }
    if (path == probe_.path) showChannels();  // meanwhile (the file may have changed: read again)
    auto* watcher = new QFutureWatcher<Probe>(this);
    connect(watcher, &QFutureWatcher<Probe>::finished, this, [this, watcher, generation] {
        if (generation == probeGeneration_) {
            probe_ = watcher->result();
            showChannels();
        }
        watcher->deleteLater();
    });
    watcher->setFuture(QtConcurrent::run([path] {
        Probe p;
        p.path = path;
        try {
            p.info = probeImage(path.toStdString());
        } catch (const std::exception& e) {
            p.error = QString::fromStdString(e.what());
        }
        return p;
    }));
}

void ModelPanel::showChannels() {
    const QString path = channelFile();
    const auto& failed = scheduler_->failedRequest();
    const bool fromFailed = failed && QString::fromStdString(failed->depthPath) == path;
    const QString current = QString::fromStdString(fromFailed ? failed->channel : doc_->project().model.channel);
    const QSignalBlocker block(channel_);
    channel_->clear();
    channel_->addItem(tr("Auto"), QString());
    channel_->setItemData(0, tr("One channel, grey + alpha, or RGB with equal channels"), Qt::ToolTipRole);
    const bool known = probe_.path == path && probe_.info;
    if (known) {
        const ImageInfo& info = *probe_.info;
        for (int c = 0; c < info.channels; ++c) {
            QString name = c < int(info.channelNames.size()) ? QString::fromStdString(info.channelNames[std::size_t(c)]) : QString();
            if (name.isEmpty()) name = QString::number(c);
            channel_->addItem(name, name);
        }
        if (info.channels >= 3) {
            channel_->addItem(tr("Luminance"), QStringLiteral("luminance"));  // not "L": a file may have an L channel
            channel_->setItemData(channel_->count() - 1, tr("0.2126 R + 0.7152 G + 0.0722 B of the stored values"), Qt::ToolTipRole);
        }
    }
    if (!current.isEmpty() && channel_->findData(current) < 0)
        channel_->addItem(known ? tr("%1 (not in this file)").arg(current) : current, current);
    channel_->setCurrentIndex(std::max(0, channel_->findData(current)));
    channel_->setEnabled(!path.isEmpty());

    QString text;
    if (path.isEmpty()) text = doc_->project().model.demoModel ? tr("(demo model)") : tr("(demo wall)");
    else if (probe_.path != path) text = tr("reading…");
    else text = probe_.info ? layoutText(*probe_.info) : probe_.error;
    if (fromFailed && !path.isEmpty()) text = tr("%1 (not loaded): %2").arg(QFileInfo(path).fileName(), text);
    layout_->setText(text);
}

void ModelPanel::showModel() {
    const auto m = scheduler_->model();
    if (!m) return;
    depthThumb_->setPixmap(thumb(m->depthThumb));
    if (m->colorThumb.isNull()) {
        colorThumb_->setPixmap(QPixmap());
        colorThumb_->setText(tr("no colour"));
    } else {
        colorThumb_->setPixmap(thumb(m->colorThumb));
    }
    info_->setText(m->info);
}

void ModelPanel::showCones() {
    auto c = scheduler_->cone(ConeKind::Relaxed);
    if (!c) c = scheduler_->cone(ConeKind::Conservative);
    if (!c || c->thumb.isNull()) {
        coneThumb_->setPixmap(QPixmap());
        coneThumb_->setText(tr("no cones"));
    } else {
        coneThumb_->setPixmap(thumb(c->thumb));
    }

    QStringList lines;
    bool stopped = false;
    for (ConeKind k : {ConeKind::Relaxed, ConeKind::Conservative}) {
        const QString kind = QString::fromUtf8(coneKindName(k));
        switch (scheduler_->coneState(k)) {
        case ProductState::NotNeeded: break;
        case ProductState::Waiting: lines << tr("%1: waits for the model").arg(kind); break;
        case ProductState::Running: lines << tr("%1: computing…").arg(kind); break;
        case ProductState::Ready: {
            const auto r = scheduler_->cone(k);
            lines << (r && r->product.fromExportedFile ? tr("%1: from the cone map file").arg(kind)
                      : r && r->product.fromCache     ? tr("%1: ready (from the cache)").arg(kind)
                                                      : tr("%1: ready").arg(kind));
            break;
        }
        case ProductState::Cancelled:
            lines << tr("%1: cone map cancelled — interval shown").arg(kind);
            stopped = true;
            break;
        case ProductState::Failed:
            lines << tr("%1: cone map failed: %2").arg(kind, scheduler_->failure(coneJob(k)));
            stopped = true;
            break;
        }
    }
    coneState_->setText(lines.isEmpty() ? tr("computed when a cone method is shown") : lines.join('\n'));
    computeCones_->setEnabled(stopped);
}

void ModelPanel::chooseDepth() {
    const QStringList files = askForFiles(tr("Depth map (or a depth map and its colour map)"), imageFileFilter(), true);
    if (files.size() > 2) {
        showNotice(tr("Not taken: %n files were chosen; choose a depth map, or a depth map and its colour map.", "",
                      int(files.size())));
        return;
    }
    if (!files.isEmpty()) takeDrop(files);
}

void ModelPanel::takeDrop(const QStringList& files) {
    const auto [depth, colour] = depthAndColour(files);
    if (!depth.isEmpty()) setFiles(depth, colour);
}

void ModelPanel::chooseColor() {
    const QStringList f = askForFiles(tr("Colour map"), imageFileFilter(), false);
    if (!f.isEmpty()) setColorFile(f.front());
}

void ModelPanel::setDepthFile(const QString& path) { setFiles(path, QString()); }

void ModelPanel::setFiles(const QString& depthPath, const QString& colorPath) {
    const std::string depth = QFileInfo(depthPath).absoluteFilePath().toStdString();
    const std::string color = colorPath.isEmpty() ? std::string() : QFileInfo(colorPath).absoluteFilePath().toStdString();
    showNotice(QString());
    scheduler_->requestModel(color.empty() ? tr("Open depth map") : tr("Open depth and colour maps"), [depth, color](Project& p) {
        // A new depth map starts afresh: the previous one's colour, normal and cone maps, its
        // inversion and channel belong to it. The same file again keeps them (a reload).
        if (p.model.demo || p.model.demoModel || p.model.depthPath != depth) {
            ModelInputs fresh;  // the model's surface stays (the demo model's maps are its own)
            if (!p.model.demoModel) {
                fresh.geometryPath = p.model.geometryPath;
                fresh.meshPath = p.model.meshPath;
            }
            fresh.triangleSize = p.model.triangleSize;
            fresh.adaptiveError = p.model.adaptiveError;
            p.model = fresh;
        }
        p.model.demo = false;
        p.model.depthPath = depth;
        if (!color.empty()) p.model.colorPath = color;
    });
}

void ModelPanel::setColorFile(const QString& path) {
    if (doc_->project().model.demo) {
        showNotice(tr("Open a depth map first: the colour map goes with it."));
        emit message(notice());
        return;
    }
    const std::string abs = QFileInfo(path).absoluteFilePath().toStdString();
    scheduler_->requestModel(tr("Open colour map"), [abs](Project& p) { p.model.colorPath = abs; });
}

void ModelPanel::setChannel(const QString& channel) {
    const std::optional<ModelInputs> failed = scheduler_->failedRequest();  // read before the request clears it
    const std::string c = channel.toStdString();
    scheduler_->requestModel(tr("Depth channel"), [failed, c](Project& p) {
        if (failed) p.model = *failed;  // the file that could not be read without a channel
        p.model.channel = c;
    });
}

void ModelPanel::clearDepth() {
    scheduler_->requestModel(tr("Clear depth map"), [](Project& p) {
        if (p.model.reliefPath.empty()) {  // nothing else gives depth: the demo wall (on the model's surface)
            ModelInputs fresh;
            if (!p.model.demoModel) {
                fresh.geometryPath = p.model.geometryPath;
                fresh.meshPath = p.model.meshPath;
            }
            fresh.triangleSize = p.model.triangleSize;
            fresh.adaptiveError = p.model.adaptiveError;
            p.model = fresh;
        } else {
            p.model.depthPath.clear();  // the relief texture's depth
        }
    });
}

void ModelPanel::clearColor() {
    scheduler_->requestModel(tr("Clear colour map"), [](Project& p) { p.model.colorPath.clear(); });
}

void ModelPanel::clearConeMap() {
    scheduler_->requestModel(tr("Clear cone map"), [](Project& p) { p.model.conePath.clear(); });
}

QString ModelPanel::macroInfo() const { return macroInfo_->text(); }

void ModelPanel::showMacro() {
    QString text;
    switch (scheduler_->state(JobKind::Macro)) {
    case ProductState::NotNeeded: text = tr("Plane"); break;
    case ProductState::Waiting:
    case ProductState::Running: text = tr("building…"); break;
    case ProductState::Ready: text = scheduler_->macro() ? scheduler_->macro()->info : tr("building…"); break;
    case ProductState::Cancelled: text = tr("cancelled (Jobs panel: Compute)"); break;
    case ProductState::Failed: text = tr("failed: %1").arg(scheduler_->failure(JobKind::Macro)); break;
    }
    macroInfo_->setText(text);
}

void ModelPanel::useMeshTexture() {
    const auto macro = scheduler_->macro();
    const ModelInputs& m = doc_->project().model;
    if (!macro || macro->macro.texturePath.empty() || m.demo || m.demoModel || !m.colorPath.empty()) return;
    const auto model = scheduler_->model();
    if (!model || !(model->key == scene::modelKey(doc_->project()))) return;  // the maps being loaded may bring one
    const QString texture = QString::fromStdString(macro->macro.texturePath);
    const QString offeredFor = QString::fromStdString(m.meshPath + '\n' + m.depthPath + '\n' + m.reliefPath);
    if (offeredFor == textureOfferedFor_) return;  // once: a colour map the user cleared stays cleared
    textureOfferedFor_ = offeredFor;
    if (!QFileInfo::exists(texture)) {
        showNotice(tr("The mesh names the texture '%1', which is missing").arg(texture));
        return;
    }
    const std::string abs = texture.toStdString();
    scheduler_->requestModel(tr("Use the mesh's texture"), [abs](Project& p) { p.model.colorPath = abs; });
}

void ModelPanel::chooseGeometry() {
    const QStringList f = askForFiles(tr("Geometry image"), tr("Geometry images (*.exr *.tif *.tiff);;All files (*)"), false);
    if (!f.isEmpty()) setGeometryFile(f.front());
}

void ModelPanel::chooseMesh() {
    const QStringList f = askForFiles(tr("Mesh"), tr("Meshes (*.obj *.ply *.gltf *.glb);;All files (*)"), false);
    if (!f.isEmpty()) setMeshFile(f.front());
}

namespace {
// The demo model's maps are procedural: without it, the demo wall's (until maps are chosen).
void leaveDemoModel(ModelInputs& m) {
    if (!m.demoModel) return;
    m.demoModel = false;
    m.demo = true;
}
}  // namespace

void ModelPanel::setGeometryFile(const QString& path) {
    const std::string abs = QFileInfo(path).absoluteFilePath().toStdString();
    showNotice(QString());
    doc_->edit(tr("Open geometry image"), [abs](Project& p) {
        leaveDemoModel(p.model);
        p.model.meshPath.clear();
        p.model.geometryPath = abs;
    });
}

void ModelPanel::setMeshFile(const QString& path) {
    const std::string abs = QFileInfo(path).absoluteFilePath().toStdString();
    showNotice(QString());
    doc_->edit(tr("Open mesh"), [abs](Project& p) {
        leaveDemoModel(p.model);
        p.model.geometryPath.clear();
        p.model.meshPath = abs;
    });
}

void ModelPanel::clearMacro() {
    doc_->edit(tr("Back to the plane"), [](Project& p) {
        leaveDemoModel(p.model);
        p.model.geometryPath.clear();
        p.model.meshPath.clear();
    });
}

void ModelPanel::chooseConeMap() {
    const QStringList f = askForFiles(tr("Cone map"), tr("Cone maps (*.exr);;All files (*)"), false);
    if (f.isEmpty()) return;
    const std::string abs = QFileInfo(f.front()).absoluteFilePath().toStdString();
    scheduler_->requestModel(tr("Open cone map"), [abs](Project& p) { p.model.conePath = abs; });
}

}  // namespace relievo::ui
