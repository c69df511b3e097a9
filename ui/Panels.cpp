#include "ui/Panels.hpp"

#include "core/relief/Method.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QMouseEvent>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>

namespace relievo::ui {

namespace {

const char* imageFilter() {
    return QT_TRANSLATE_NOOP("Relievo", "Images (*.png *.tif *.tiff *.exr *.hdr *.jpg *.jpeg *.pgm *.ppm);;All files (*)");
}

QDoubleSpinBox* spin(double lo, double hi, double stepSize, int decimals, const QString& suffix = {}) {
    auto* s = new QDoubleSpinBox;
    s->setRange(lo, hi);
    s->setSingleStep(stepSize);
    s->setDecimals(decimals);
    s->setSuffix(suffix);
    s->setKeyboardTracking(false);
    return s;
}

QSpinBox* ispin(int lo, int hi) {
    auto* s = new QSpinBox;
    s->setRange(lo, hi);
    s->setKeyboardTracking(false);
    return s;
}

const struct {
    DisplayMode mode;
    const char* label;
} displayModes[] = {
    {DisplayMode::Shaded, QT_TRANSLATE_NOOP("Relievo", "Shaded")},
    {DisplayMode::Albedo, QT_TRANSLATE_NOOP("Relievo", "Albedo")},
    {DisplayMode::Normals, QT_TRANSLATE_NOOP("Relievo", "Normals")},
    {DisplayMode::Depth, QT_TRANSLATE_NOOP("Relievo", "Depth at hit")},
    {DisplayMode::HitSteps, QT_TRANSLATE_NOOP("Relievo", "Hit steps (heat map)")},
};

QString methodLabel(Method m) { return QString::fromUtf8(methodName(m).data()); }

}  // namespace

FileDropEdit::FileDropEdit(QWidget* parent) : QLineEdit(parent) {
    setAcceptDrops(true);
    setReadOnly(true);
    setPlaceholderText(tr("drop an image here"));
}

void FileDropEdit::dragEnterEvent(QDragEnterEvent* e) {
    if (e->mimeData()->hasUrls() && e->mimeData()->urls().size() == 1 && e->mimeData()->urls()[0].isLocalFile())
        e->acceptProposedAction();
}

void FileDropEdit::dropEvent(QDropEvent* e) {
    emit fileDropped(e->mimeData()->urls()[0].toLocalFile());
    e->acceptProposedAction();
}

// ---- Model

ModelPanel::ModelPanel(Document* doc, ModelRequest requestModel, QWidget* parent)
    : QWidget(parent), doc_(doc), request_(std::move(requestModel)) {
    auto* form = new QFormLayout;
    auto row = [&](FileDropEdit*& edit, const QString& tip, void (ModelPanel::*choose)()) {
        auto* box = new QHBoxLayout;
        edit = new FileDropEdit;
        edit->setToolTip(tip);
        auto* browse = new QToolButton;
        browse->setText(QStringLiteral("…"));
        browse->setToolTip(tr("Choose a file"));
        box->addWidget(edit);
        box->addWidget(browse);
        connect(browse, &QToolButton::clicked, this, choose);
        return box;
    };
    form->addRow(tr("Depth map"), row(depth_, tr("0 = top surface, 1 = deepest point"), &ModelPanel::chooseDepth));
    form->addRow(tr("Colour map"), row(color_, tr("Albedo; pure yellow marks pixels with no data"), &ModelPanel::chooseColor));
    form->addRow(tr("Cone map"), row(cone_, tr("An exported cone map (relievo-cli conemap); otherwise computed when a cone method is chosen"),
                                     &ModelPanel::chooseConeMap));
    connect(cone_, &FileDropEdit::fileDropped, this, [this](const QString& f) {
        const std::string abs = QFileInfo(f).absoluteFilePath().toStdString();
        request_(tr("Open cone map"), [abs](Project& p) { p.model.conePath = abs; });
    });
    connect(depth_, &FileDropEdit::fileDropped, this, &ModelPanel::setDepthFile);
    connect(color_, &FileDropEdit::fileDropped, this, &ModelPanel::setColorFile);
    auto* demo = new QPushButton(tr("Use the demo wall"));
    connect(demo, &QPushButton::clicked, this, [this] {
        request_(tr("Use demo scene"), [](Project& p) { p.model = ModelInputs{}; });
    });
    form->addRow(QString(), demo);
    invert_ = new QCheckBox(tr("Invert (white is high)"));
    normalise_ = new QCheckBox(tr("Normalise min..max to 0..1"));
    tiling_ = new QCheckBox(tr("Tiling texture"));
    depthScale_ = spin(0.001, 1.0, 0.005, 3);
    depthScale_->setToolTip(tr("Depth of the relief volume in plane widths"));
    form->addRow(QString(), invert_);
    form->addRow(QString(), normalise_);
    form->addRow(tr("Depth scale"), depthScale_);
    form->addRow(QString(), tiling_);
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

    connect(invert_, &QCheckBox::toggled, this, [this](bool on) {
        request_(on ? tr("Invert depth") : tr("Do not invert depth"), [on](Project& p) { p.model.invert = on; });
    });
    connect(normalise_, &QCheckBox::toggled, this, [this](bool on) {
        request_(tr("Normalise depth"), [on](Project& p) { p.model.normalise = on; });
    });
    connect(tiling_, &QCheckBox::toggled, this, [this](bool on) {
        doc_->edit(tr("Tiling"), [on](Project& p) { p.render.tiling = on; });
    });
    connect(depthScale_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
        doc_->edit(tr("Depth scale"), [v](Project& p) { p.render.depthScale = v; }, KeyDepthScale);
    });
    connect(doc_, &Document::changed, this, &ModelPanel::refresh);
    refresh();
}

void ModelPanel::chooseDepth() {
    const QString f = QFileDialog::getOpenFileName(this, tr("Depth map"), QString(), tr(imageFilter()));
    if (!f.isEmpty()) setDepthFile(f);
}

void ModelPanel::chooseColor() {
    const QString f = QFileDialog::getOpenFileName(this, tr("Colour map"), QString(), tr(imageFilter()));
    if (!f.isEmpty()) setColorFile(f);
}

void ModelPanel::setDepthFile(const QString& path) { setFiles(path, QString()); }

void ModelPanel::setFiles(const QString& depthPath, const QString& colorPath) {
    const std::string depth = QFileInfo(depthPath).absoluteFilePath().toStdString();
    const std::string color = colorPath.isEmpty() ? std::string() : QFileInfo(colorPath).absoluteFilePath().toStdString();
    request_(color.empty() ? tr("Open depth map") : tr("Open depth and colour maps"), [depth, color](Project& p) {
        if (p.model.demo) p.model.colorPath.clear();
        p.model.demo = false;
        p.model.depthPath = depth;
        p.model.reliefPath.clear();
        if (!color.empty()) p.model.colorPath = color;
    });
}

void ModelPanel::setColorFile(const QString& path) {
    if (doc_->project().model.demo) {
        QMessageBox::information(this, tr("Colour map"), tr("Open a depth map first: the colour map goes with it."));
        return;
    }
    const std::string abs = QFileInfo(path).absoluteFilePath().toStdString();
    request_(tr("Open colour map"), [abs](Project& p) { p.model.colorPath = abs; });
}

void ModelPanel::chooseConeMap() {
    const QString f = QFileDialog::getOpenFileName(this, tr("Cone map"), QString(), tr("Cone maps (*.exr)"));
    if (f.isEmpty()) return;
    const std::string abs = QFileInfo(f).absoluteFilePath().toStdString();
    request_(tr("Open cone map"), [abs](Project& p) { p.model.conePath = abs; });
}

void ModelPanel::setConeThumb(const QImage& cones) {
    if (cones.isNull()) coneThumb_->setText(tr("no cones"));
    else coneThumb_->setPixmap(QPixmap::fromImage(cones.scaled(72, 72, Qt::KeepAspectRatio, Qt::SmoothTransformation)));
}

void ModelPanel::setLoaded(const QImage& depthThumb, const QImage& colorThumb, const QString& info) {
    depthThumb_->setPixmap(QPixmap::fromImage(depthThumb.scaled(72, 72, Qt::KeepAspectRatio, Qt::SmoothTransformation)));
    if (colorThumb.isNull()) colorThumb_->setText(tr("no colour"));
    else colorThumb_->setPixmap(QPixmap::fromImage(colorThumb.scaled(72, 72, Qt::KeepAspectRatio, Qt::SmoothTransformation)));
    info_->setText(info);
}

void ModelPanel::refresh() {
    const Project& p = doc_->project();
    const QSignalBlocker b1(invert_), b2(normalise_), b3(tiling_), b4(depthScale_);
    depth_->setText(p.model.demo ? tr("(demo wall)") : QString::fromStdString(p.model.depthPath));
    color_->setText(p.model.demo ? tr("(demo wall)") : QString::fromStdString(p.model.colorPath));
    cone_->setText(p.model.conePath.empty() ? QString() : QString::fromStdString(p.model.conePath));
    invert_->setChecked(p.model.invert);
    normalise_->setChecked(p.model.normalise);
    tiling_->setChecked(p.render.tiling);
    depthScale_->setValue(p.render.depthScale);
}

// ---- Probe (lights)

ProbePreview::ProbePreview(QWidget* parent) : QLabel(parent) {
    setMouseTracking(true);
    setMinimumHeight(120);
    setAlignment(Qt::AlignCenter);
    setFrameShape(QFrame::StyledPanel);
    setText(tr("no probe"));
}

void ProbePreview::setProbe(std::shared_ptr<const Image> probe, const QImage& shown) {
    probe_ = std::move(probe);
    if (shown.isNull()) {
        setPixmap(QPixmap());
        setText(tr("no probe"));
        shownSize_ = {};
        return;
    }
    const QImage scaled = shown.scaledToWidth(std::max(200, width() - 8), Qt::SmoothTransformation);
    shownSize_ = scaled.size();
    setPixmap(QPixmap::fromImage(scaled));
}

bool ProbePreview::toProbe(const QPoint& at, double& fx, double& fy) const {
    if (shownSize_.isEmpty()) return false;
    const QPoint origin((width() - shownSize_.width()) / 2, (height() - shownSize_.height()) / 2);
    fx = double(at.x() - origin.x()) / shownSize_.width();
    fy = double(at.y() - origin.y()) / shownSize_.height();
    return fx >= 0 && fx < 1 && fy >= 0 && fy < 1;
}

void ProbePreview::mouseMoveEvent(QMouseEvent* e) {
    double fx, fy;
    if (!toProbe(e->position().toPoint(), fx, fy)) return;
    if (probe_ && !probe_->empty()) {
        const int x = std::min(probe_->width - 1, int(fx * probe_->width)), y = std::min(probe_->height - 1, int(fy * probe_->height));
        emit hovered(tr("pixel (%1, %2): %3  %4  %5").arg(x).arg(y)
                         .arg(probe_->at(x, y, 0), 0, 'g', 4).arg(probe_->at(x, y, 1), 0, 'g', 4).arg(probe_->at(x, y, 2), 0, 'g', 4));
    }
    if (e->buttons() & Qt::LeftButton) emit dragged((fx - 0.5) * 360.0, (0.5 - fy) * 180.0);
}

void ProbePreview::mousePressEvent(QMouseEvent* e) {
    double fx, fy;
    if (e->button() == Qt::LeftButton && toProbe(e->position().toPoint(), fx, fy)) emit dragged((fx - 0.5) * 360.0, (0.5 - fy) * 180.0);
}

ProbePanel::ProbePanel(Document* doc, QWidget* parent) : QWidget(parent), doc_(doc) {
    auto* layout = new QVBoxLayout;
    auto* env = new QGroupBox(tr("Environment"));
    auto* ef = new QFormLayout;
    mode_ = new QComboBox;
    mode_->addItem(tr("Point light"), int(LightingMode::PointLight));
    mode_->addItem(tr("Probe lights (shadowed)"), int(LightingMode::LightSet));
    mode_->addItem(tr("SH9 irradiance (fast)"), int(LightingMode::SH9));
    ef->addRow(tr("Lighting"), mode_);
    auto fileRow = [&](FileDropEdit*& edit, const QString& title, const QString& filter, std::function<void(Project&, const std::string&)> set) {
        auto* box = new QHBoxLayout;
        edit = new FileDropEdit;
        auto* browse = new QToolButton;
        browse->setText(QStringLiteral("…"));
        box->addWidget(edit);
        box->addWidget(browse);
        auto apply = [this, title, set](const QString& f) {
            if (f.isEmpty()) return;
            const std::string abs = QFileInfo(f).absoluteFilePath().toStdString();
            doc_->edit(title, [&](Project& p) { set(p, abs); });
        };
        connect(edit, &FileDropEdit::fileDropped, this, apply);
        connect(browse, &QToolButton::clicked, this, [this, title, filter, apply] {
            apply(QFileDialog::getOpenFileName(this, title, QString(), filter));
        });
        return box;
    };
    ef->addRow(tr("Probe"), fileRow(probeFile_, tr("Open probe"), tr("HDR probes (*.exr *.hdr *.tif *.tiff)"), [](Project& p, const std::string& f) {
                   p.probe.probePath = f;
                   p.probe.demoSky = false;
                   p.probe.lightSetPath.clear();
                   if (p.render.lighting == LightingMode::PointLight) p.render.lighting = LightingMode::LightSet;
               }));
    demoSky_ = new QCheckBox(tr("Demo sky (drag the sun on the preview)"));
    ef->addRow(QString(), demoSky_);
    sunAz_ = spin(-180, 180, 5, 1, QStringLiteral("°"));
    sunEl_ = spin(-10, 90, 5, 1, QStringLiteral("°"));
    turbidity_ = spin(1.7, 20, 0.5, 1);
    ef->addRow(tr("Sun azimuth"), sunAz_);
    ef->addRow(tr("Sun elevation"), sunEl_);
    ef->addRow(tr("Turbidity"), turbidity_);
    ef->addRow(tr("Light set"), fileRow(lightSetFile_, tr("Open light set"), tr("Light sets (*.json *.exr)"), [](Project& p, const std::string& f) {
                   p.probe.lightSetPath = f;
                   if (p.render.lighting == LightingMode::PointLight) p.render.lighting = LightingMode::LightSet;
               }));
    count_ = ispin(1, 1024);
    ef->addRow(tr("Lights"), count_);
    placement_ = new QComboBox;
    placement_->addItem(tr("Floor (normal to the zenith)"), 1);
    placement_->addItem(tr("Wall (normal to the horizon)"), 0);
    ef->addRow(tr("Placement"), placement_);
    rotation_ = spin(-360, 360, 5, 1, QStringLiteral("°"));
    rotation_->setWrapping(true);
    ef->addRow(tr("Rotation"), rotation_);
    markers_ = new QCheckBox(tr("Light markers in the view"));
    ef->addRow(QString(), markers_);
    background_ = new QCheckBox(tr("Probe as background"));
    ef->addRow(QString(), background_);
    connect(background_, &QCheckBox::toggled, this, [this](bool on) {
        doc_->edit(tr("Probe background"), [on](Project& p) { p.render.environmentBackground = on; });
    });
    preview_ = new ProbePreview;
    ef->addRow(preview_);
    previewExposure_ = spin(-20, 20, 0.5, 1, tr(" EV"));
    ef->addRow(tr("Preview exposure"), previewExposure_);
    readout_ = new QLabel;
    readout_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    probeInfo_ = new QLabel;
    probeInfo_->setWordWrap(true);
    ef->addRow(readout_);
    ef->addRow(probeInfo_);
    env->setLayout(ef);
    layout->addWidget(env);
    connect(preview_, &ProbePreview::hovered, readout_, &QLabel::setText);
    connect(preview_, &ProbePreview::dragged, this, [this](double az, double el) {
        if (!doc_->project().probe.demoSky) return;
        doc_->edit(tr("Move the sun"), [&](Project& p) {
            p.probe.sunAzimuth = az;
            p.probe.sunElevation = std::clamp(el, -10.0, 90.0);
        }, KeySun);
    });
    connect(mode_, &QComboBox::currentIndexChanged, this, [this](int i) {
        const LightingMode m = LightingMode(mode_->itemData(i).toInt());
        doc_->edit(tr("Lighting: %1").arg(mode_->itemText(i)), [m](Project& p) { p.render.lighting = m; });
    });
    connect(demoSky_, &QCheckBox::toggled, this, [this](bool on) {
        doc_->edit(on ? tr("Demo sky") : tr("No demo sky"), [on](Project& p) {
            p.probe.demoSky = on;
            if (on) {
                p.probe.probePath.clear();
                p.probe.lightSetPath.clear();
                if (p.render.lighting == LightingMode::PointLight) p.render.lighting = LightingMode::LightSet;
            }
        });
    });
    connect(placement_, &QComboBox::currentIndexChanged, this, [this](int i) {
        const bool floor = placement_->itemData(i).toInt() == 1;
        doc_->edit(tr("Probe placement"), [floor](Project& p) { p.render.probeOnFloor = floor; });
    });
    connect(markers_, &QCheckBox::toggled, this, [this](bool on) {
        doc_->edit(tr("Light markers"), [on](Project& p) { p.probe.markers = on; });
    });
    connect(count_, &QSpinBox::valueChanged, this, [this](int n) {
        doc_->edit(tr("Light count"), [n](Project& p) { p.probe.lightCount = n; }, KeyLightCount);
    });
    auto bindD = [this](QDoubleSpinBox* sp, const QString& text, int key, auto setter) {
        connect(sp, &QDoubleSpinBox::valueChanged, this, [this, text, key, setter](double v) {
            doc_->edit(text, [&](Project& p) { setter(p, v); }, key);
        });
    };
    bindD(sunAz_, tr("Sun azimuth"), KeySun, [](Project& p, double v) { p.probe.sunAzimuth = v; });
    bindD(sunEl_, tr("Sun elevation"), KeySun, [](Project& p, double v) { p.probe.sunElevation = v; });
    bindD(turbidity_, tr("Turbidity"), KeyTurbidity, [](Project& p, double v) { p.probe.turbidity = v; });
    bindD(rotation_, tr("Probe rotation"), KeyProbeRotation, [](Project& p, double v) { p.render.probeRotation = v; });
    bindD(previewExposure_, tr("Preview exposure"), KeyPreviewExposure, [](Project& p, double v) { p.probe.previewExposure = v; });

    auto* lightBox = new QGroupBox(tr("Point light"));
    auto* form = new QFormLayout;
    azimuth_ = spin(-360, 360, 5, 1, QStringLiteral("°"));
    azimuth_->setWrapping(true);
    elevation_ = spin(-90, 90, 5, 1, QStringLiteral("°"));
    point_ = new QCheckBox(tr("Point light (else distant)"));
    distance_ = spin(0.05, 100, 0.1, 2);
    color_ = new QPushButton;
    ambient_ = spin(0, 10, 0.02, 3);
    specular_ = spin(0, 10, 0.05, 3);
    shininess_ = spin(1, 10000, 4, 1);
    form->addRow(tr("Azimuth"), azimuth_);
    form->addRow(tr("Elevation"), elevation_);
    form->addRow(QString(), point_);
    form->addRow(tr("Distance"), distance_);
    form->addRow(tr("Colour"), color_);
    form->addRow(tr("Ambient"), ambient_);
    form->addRow(tr("Specular"), specular_);
    form->addRow(tr("Shininess"), shininess_);
    lightBox->setLayout(form);
    layout->addWidget(lightBox);
    layout->addStretch();
    setLayout(layout);

    auto bind = [this](QDoubleSpinBox* s, const QString& text, int key, auto setter) {
        connect(s, &QDoubleSpinBox::valueChanged, this, [this, text, key, setter](double v) {
            doc_->edit(text, [&](Project& p) { setter(p, v); }, key);
        });
    };
    bind(azimuth_, tr("Light azimuth"), KeyLightAzimuth, [](Project& p, double v) { p.render.light.azimuth = v; });
    bind(elevation_, tr("Light elevation"), KeyLightElevation, [](Project& p, double v) { p.render.light.elevation = v; });
    bind(distance_, tr("Light distance"), KeyLightDistance, [](Project& p, double v) { p.render.light.distance = v; });
    bind(ambient_, tr("Ambient"), KeyAmbient, [](Project& p, double v) { p.render.material.ambient = float(v); });
    bind(specular_, tr("Specular"), KeySpecular, [](Project& p, double v) { p.render.material.specular = float(v); });
    bind(shininess_, tr("Shininess"), KeyShininess, [](Project& p, double v) { p.render.material.shininess = float(v); });
    connect(point_, &QCheckBox::toggled, this, [this](bool on) {
        doc_->edit(on ? tr("Point light") : tr("Distant light"), [on](Project& p) { p.render.light.isPoint = on; });
    });
    connect(color_, &QPushButton::clicked, this, [this] {
        const glm::vec3 c = doc_->project().render.light.color;
        const float peak = std::max({c.r, c.g, c.b, 1.0f});
        QColor chosen = QColorDialog::getColor(QColor::fromRgbF(c.r / peak, c.g / peak, c.b / peak), this, tr("Light colour"));
        if (!chosen.isValid()) return;
        doc_->edit(tr("Light colour"), [&](Project& p) {
            p.render.light.color = glm::vec3(float(chosen.redF()), float(chosen.greenF()), float(chosen.blueF())) * peak;
        });
    });
    connect(doc_, &Document::changed, this, &ProbePanel::refresh);
    refresh();
}

void ProbePanel::setPreview(std::shared_ptr<const Image> probe, const QImage& overlay, const QString& info) {
    preview_->setProbe(std::move(probe), overlay);
    probeInfo_->setText(info);
}

void ProbePanel::refresh() {
    {
        const Project& p = doc_->project();
        const QSignalBlocker a(mode_), b(placement_), c(demoSky_), d(markers_), e(sunAz_), f(sunEl_), g(turbidity_), h(rotation_),
            i(previewExposure_), j(count_);
        mode_->setCurrentIndex(mode_->findData(int(p.render.lighting)));
        placement_->setCurrentIndex(placement_->findData(p.render.probeOnFloor ? 1 : 0));
        demoSky_->setChecked(p.probe.demoSky);
        markers_->setChecked(p.probe.markers);
        const QSignalBlocker k(background_);
        background_->setChecked(p.render.environmentBackground);
        sunAz_->setValue(p.probe.sunAzimuth);
        sunEl_->setValue(p.probe.sunElevation);
        turbidity_->setValue(p.probe.turbidity);
        for (QWidget* w : std::initializer_list<QWidget*>{sunAz_, sunEl_, turbidity_}) w->setEnabled(p.probe.demoSky);
        rotation_->setValue(std::remainder(p.render.probeRotation, 360.0));
        previewExposure_->setValue(p.probe.previewExposure);
        count_->setValue(std::min(p.probe.lightCount, 1024));
        count_->setEnabled(p.probe.lightSetPath.empty());
        probeFile_->setText(QString::fromStdString(p.probe.probePath));
        lightSetFile_->setText(QString::fromStdString(p.probe.lightSetPath));
    }
    const Light& l = doc_->project().render.light;
    const Material& m = doc_->project().render.material;
    const QSignalBlocker b1(azimuth_), b2(elevation_), b3(distance_), b4(ambient_), b5(specular_), b6(shininess_), b7(point_);
    azimuth_->setValue(std::remainder(l.azimuth, 360.0));
    elevation_->setValue(l.elevation);
    point_->setChecked(l.isPoint);
    distance_->setValue(l.distance);
    distance_->setEnabled(l.isPoint);
    ambient_->setValue(m.ambient);
    specular_->setValue(m.specular);
    shininess_->setValue(m.shininess);
    const float peak = std::max({l.color.r, l.color.g, l.color.b, 1.0f});
    const QColor c = QColor::fromRgbF(l.color.r / peak, l.color.g / peak, l.color.b / peak);
    color_->setStyleSheet(QString("background-color: %1").arg(c.name()));
    color_->setText(peak > 1.0f ? QString("× %1").arg(peak, 0, 'g', 3) : QString());
}

// ---- Algorithm

AlgorithmPanel::AlgorithmPanel(Document* doc, QWidget* parent) : QWidget(parent), doc_(doc) {
    auto* form = new QFormLayout;
    method_ = new QComboBox;
    splitMethod_ = new QComboBox;
    for (Method m : allMethods) {
        method_->addItem(methodLabel(m), int(m));
        splitMethod_->addItem(methodLabel(m), int(m));
    }
    shadows_ = new QCheckBox(tr("Self-shadows"));
    shadows_->setToolTip(tr("For the methods that search along the ray"));
    display_ = new QComboBox;
    for (const auto& d : displayModes) display_->addItem(tr(d.label), int(d.mode));
    split_ = new QCheckBox(tr("Split view: compare with"));
    exposure_ = spin(-16, 16, 0.25, 2, tr(" EV"));
    toneMap_ = new QComboBox;
    toneMap_->addItem(tr("Clamp"), int(ToneMap::Clamp));
    toneMap_->addItem(tr("Reinhard"), int(ToneMap::Reinhard));
    toneMap_->addItem(tr("ACES"), int(ToneMap::Aces));
    form->addRow(tr("Method"), method_);
    form->addRow(QString(), shadows_);
    form->addRow(tr("Display"), display_);
    form->addRow(split_, splitMethod_);
    form->addRow(tr("Exposure"), exposure_);
    form->addRow(tr("Tone curve"), toneMap_);
    setLayout(form);

    connect(method_, &QComboBox::currentIndexChanged, this, [this](int i) {
        const Method m = Method(method_->itemData(i).toInt());
        doc_->edit(tr("Method: %1").arg(methodLabel(m)), [m](Project& p) { p.render.method = m; });
    });
    connect(splitMethod_, &QComboBox::currentIndexChanged, this, [this](int i) {
        const Method m = Method(splitMethod_->itemData(i).toInt());
        doc_->edit(tr("Compare with %1").arg(methodLabel(m)), [m](Project& p) { p.splitMethod = m; });
    });
    connect(display_, &QComboBox::currentIndexChanged, this, [this](int i) {
        const DisplayMode d = DisplayMode(display_->itemData(i).toInt());
        doc_->edit(tr("Display: %1").arg(display_->itemText(i)), [d](Project& p) { p.render.display = d; });
    });
    connect(toneMap_, &QComboBox::currentIndexChanged, this, [this](int i) {
        const ToneMap t = ToneMap(toneMap_->itemData(i).toInt());
        doc_->edit(tr("Tone curve"), [t](Project& p) { p.render.toneMap = t; });
    });
    connect(shadows_, &QCheckBox::toggled, this, [this](bool on) {
        doc_->edit(on ? tr("Shadows on") : tr("Shadows off"), [on](Project& p) { p.render.shadows = on; });
    });
    connect(split_, &QCheckBox::toggled, this, [this](bool on) {
        doc_->edit(on ? tr("Split view") : tr("Single view"), [on](Project& p) { p.splitView = on; });
    });
    connect(exposure_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
        doc_->edit(tr("Exposure"), [v](Project& p) { p.render.exposure = float(v); }, KeyExposure);
    });
    connect(doc_, &Document::changed, this, &AlgorithmPanel::refresh);
    refresh();
}

void AlgorithmPanel::refresh() {
    const Project& p = doc_->project();
    const QSignalBlocker b1(method_), b2(splitMethod_), b3(display_), b4(toneMap_), b5(shadows_), b6(split_), b7(exposure_);
    method_->setCurrentIndex(method_->findData(int(p.render.method)));
    splitMethod_->setCurrentIndex(splitMethod_->findData(int(p.splitMethod)));
    splitMethod_->setEnabled(p.splitView);
    display_->setCurrentIndex(display_->findData(int(p.render.display)));
    toneMap_->setCurrentIndex(toneMap_->findData(int(p.render.toneMap)));
    shadows_->setChecked(p.render.shadows);
    shadows_->setEnabled(methodSearches(p.render.method) || (p.splitView && methodSearches(p.splitMethod)));
    split_->setChecked(p.splitView);
    exposure_->setValue(p.render.exposure);
}

// ---- Steps

StepsPanel::StepsPanel(Document* doc, QWidget* parent) : QWidget(parent), doc_(doc) {
    auto* form = new QFormLayout;
    linear_ = ispin(1, maxStepCount);
    binary_ = ispin(0, 30);
    secant_ = ispin(0, maxStepCount);
    iterations_ = ispin(0, maxStepCount);
    cone_ = ispin(0, maxStepCount);
    cone_->setToolTip(tr("Cone steps (cone, cone-secant, cone-conservative)"));
    linear_->setToolTip(tr("Linear search steps (linear, relief, interval; the cone methods' fallback)"));
    binary_->setToolTip(tr("Binary halvings (binary, relief)"));
    secant_->setToolTip(tr("Secant steps (interval)"));
    iterations_->setToolTip(tr("Parallax iterations (iterative parallax)"));
    form->addRow(tr("Linear"), linear_);
    form->addRow(tr("Binary"), binary_);
    form->addRow(tr("Secant"), secant_);
    form->addRow(tr("Parallax iterations"), iterations_);
    form->addRow(tr("Cone"), cone_);
    auto* reset = new QPushButton(tr("Restore defaults"));
    form->addRow(QString(), reset);
    setLayout(form);
    auto bind = [this](QSpinBox* s, const QString& text, int key, int StepCounts::*field) {
        connect(s, &QSpinBox::valueChanged, this, [this, text, key, field](int v) {
            doc_->edit(text, [&](Project& p) { p.render.steps.*field = v; }, key);
        });
    };
    bind(linear_, tr("Linear steps"), KeyLinear, &StepCounts::linear);
    bind(binary_, tr("Binary steps"), KeyBinary, &StepCounts::binary);
    bind(secant_, tr("Secant steps"), KeySecant, &StepCounts::secant);
    bind(iterations_, tr("Parallax iterations"), KeyIterations, &StepCounts::iterations);
    bind(cone_, tr("Cone steps"), KeyCone, &StepCounts::cone);
    connect(reset, &QPushButton::clicked, this, [this] {
        doc_->edit(tr("Restore default steps"), [](Project& p) { p.render.steps = StepCounts{}; });
    });
    connect(doc_, &Document::changed, this, &StepsPanel::refresh);
    refresh();
}

void StepsPanel::refresh() {
    const Project& p = doc_->project();
    const QSignalBlocker b1(linear_), b2(binary_), b3(secant_), b4(iterations_), b5(cone_);
    linear_->setValue(p.render.steps.linear);
    binary_->setValue(p.render.steps.binary);
    secant_->setValue(p.render.steps.secant);
    iterations_->setValue(p.render.steps.iterations);
    cone_->setValue(p.render.steps.cone);
    // Grey out the kinds of step that neither shown method uses.
    auto used = [&](StepKind k) { return methodUses(p.render.method, k) || (p.splitView && methodUses(p.splitMethod, k)); };
    linear_->setEnabled(used(StepKind::Linear));
    binary_->setEnabled(used(StepKind::Binary));
    secant_->setEnabled(used(StepKind::Secant));
    iterations_->setEnabled(used(StepKind::Iterations));
    cone_->setEnabled(used(StepKind::Cone));
}

// ---- Jobs

JobsPanel::JobsPanel(JobManager* jobs, QWidget* parent) : QWidget(parent), jobs_(jobs) {
    auto* outer = new QVBoxLayout;
    list_ = new QVBoxLayout;
    empty_ = new QLabel(tr("No jobs running"));
    empty_->setEnabled(false);
    outer->addWidget(empty_);
    outer->addLayout(list_);
    outer->addStretch();
    setLayout(outer);
    connect(jobs_, &JobManager::jobStarted, this, &JobsPanel::rebuild);
    connect(jobs_, &JobManager::jobFinished, this, &JobsPanel::rebuild);
    connect(jobs_, &JobManager::jobProgress, this, [this](int id, double f) {
        if (auto* bar = findChild<QProgressBar*>(QString("job%1").arg(id))) bar->setValue(int(f * 1000));
    });
    auto* tick = new QTimer(this);
    tick->setInterval(250);
    connect(tick, &QTimer::timeout, this, [this] {
        for (const auto& [id, job] : jobs_->jobs())
            if (auto* l = findChild<QLabel*>(QString("elapsed%1").arg(id)))
                l->setText(QString("%1 s").arg(job.elapsed.elapsed() / 1000.0, 0, 'f', 1));
    });
    tick->start();
}

void JobsPanel::rebuild() {
    while (QLayoutItem* item = list_->takeAt(0)) {
        if (QWidget* w = item->widget()) {
            w->setParent(nullptr);  // gone now: not painted (nor grabbed), not found by findChild
            w->deleteLater();
        }
        delete item;
    }
    empty_->setVisible(jobs_->jobs().empty());
    for (const auto& [id, job] : jobs_->jobs()) {
        auto* row = new QWidget;
        auto* h = new QHBoxLayout(row);
        h->setContentsMargins(0, 0, 0, 0);
        auto* name = new QLabel(job.name);
        auto* bar = new QProgressBar;
        bar->setObjectName(QString("job%1").arg(id));
        bar->setRange(0, 1000);
        bar->setValue(int(job.progress * 1000));
        bar->setTextVisible(false);
        auto* elapsed = new QLabel(QString("%1 s").arg(job.elapsed.elapsed() / 1000.0, 0, 'f', 1));
        elapsed->setObjectName(QString("elapsed%1").arg(id));
        auto* cancel = new QToolButton;
        cancel->setText(tr("Cancel"));
        cancel->setObjectName(QString("cancel%1").arg(id));
        const int jobId = id;
        connect(cancel, &QToolButton::clicked, this, [this, jobId] { jobs_->cancel(jobId); });
        h->addWidget(name);
        h->addWidget(bar, 1);
        h->addWidget(elapsed);
        h->addWidget(cancel);
        list_->addWidget(row);
    }
}

}  // namespace relievo::ui
