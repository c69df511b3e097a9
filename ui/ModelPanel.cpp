#include "ui/ModelPanel.hpp"

#include "ui/Document.hpp"
#include "ui/FileDropEdit.hpp"
#include "ui/ParameterControls.hpp"
#include "ui/Scheduler.hpp"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QSignalBlocker>
#include <QToolButton>

namespace relievo::ui {

namespace {
const char* imageFilter() {
    return QT_TRANSLATE_NOOP("Relievo", "Images (*.png *.tif *.tiff *.exr *.hdr *.jpg *.jpeg *.pgm *.ppm);;All files (*)");
}
QPixmap thumb(const QImage& img) { return QPixmap::fromImage(img.scaled(72, 72, Qt::KeepAspectRatio, Qt::SmoothTransformation)); }
}  // namespace

ModelPanel::ModelPanel(Document* doc, Scheduler* scheduler, QWidget* parent)
    : QWidget(parent), doc_(doc), scheduler_(scheduler), controls_(new ParameterControls(doc, this)) {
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
        scheduler_->requestModel(tr("Open cone map"), [abs](Project& p) { p.model.conePath = abs; });
    });
    connect(depth_, &FileDropEdit::fileDropped, this, &ModelPanel::setDepthFile);
    connect(color_, &FileDropEdit::fileDropped, this, &ModelPanel::setColorFile);
    auto* demo = new QPushButton(tr("Use the demo wall"));
    connect(demo, &QPushButton::clicked, this, [this] {
        scheduler_->requestModel(tr("Use demo scene"), [](Project& p) { p.model = ModelInputs{}; });
    });
    form->addRow(QString(), demo);
    invert_ = new QCheckBox(tr("Invert (white is high)"));
    normalise_ = new QCheckBox(tr("Normalise min..max to 0..1"));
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
    controls_->onChange({Param::ModelDemo, Param::DepthPath, Param::ColorPath, Param::ConePath, Param::Invert, Param::Normalise},
                        [this] {
                            const ModelInputs& m = doc_->project().model;
                            const QSignalBlocker b1(invert_), b2(normalise_);
                            depth_->setText(m.demo ? tr("(demo wall)") : QString::fromStdString(m.depthPath));
                            color_->setText(m.demo ? tr("(demo wall)") : QString::fromStdString(m.colorPath));
                            cone_->setText(QString::fromStdString(m.conePath));
                            invert_->setChecked(m.invert);
                            normalise_->setChecked(m.normalise);
                        });
    // A request that did not reach the document: show the document's values again.
    connect(scheduler_, &Scheduler::requestEnded, this, [this](bool committed) {
        if (!committed) controls_->refreshAll();
    });
    connect(scheduler_, &Scheduler::modelChanged, this, &ModelPanel::showModel);
    connect(scheduler_, &Scheduler::conesChanged, this, &ModelPanel::showCones);
    connect(scheduler_, &Scheduler::sceneChanged, this, &ModelPanel::showCones);
    controls_->refreshAll();
    showModel();
    showCones();
}

void ModelPanel::showModel() {
    const auto m = scheduler_->model();
    if (!m) return;
    depthThumb_->setPixmap(thumb(m->depthThumb));
    if (m->colorThumb.isNull()) colorThumb_->setText(tr("no colour"));
    else colorThumb_->setPixmap(thumb(m->colorThumb));
    info_->setText(m->info);
}

void ModelPanel::showCones() {
    auto c = scheduler_->cone(ConeKind::Relaxed);
    if (!c) c = scheduler_->cone(ConeKind::Conservative);
    if (!c || c->thumb.isNull()) coneThumb_->setText(tr("no cones"));
    else coneThumb_->setPixmap(thumb(c->thumb));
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
    scheduler_->requestModel(color.empty() ? tr("Open depth map") : tr("Open depth and colour maps"), [depth, color](Project& p) {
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
    scheduler_->requestModel(tr("Open colour map"), [abs](Project& p) { p.model.colorPath = abs; });
}

void ModelPanel::chooseConeMap() {
    const QString f = QFileDialog::getOpenFileName(this, tr("Cone map"), QString(), tr("Cone maps (*.exr)"));
    if (f.isEmpty()) return;
    const std::string abs = QFileInfo(f).absoluteFilePath().toStdString();
    scheduler_->requestModel(tr("Open cone map"), [abs](Project& p) { p.model.conePath = abs; });
}

}  // namespace relievo::ui
