#include "ui/ProbePanel.hpp"

#include "ui/Document.hpp"
#include "ui/FileDropEdit.hpp"
#include "ui/ParameterControls.hpp"
#include "ui/ProbePreview.hpp"
#include "ui/Scheduler.hpp"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>

#include <algorithm>
#include <functional>

namespace relievo::ui {

ProbePanel::ProbePanel(Document* doc, Scheduler* scheduler, QWidget* parent)
    : QWidget(parent), doc_(doc), scheduler_(scheduler), controls_(new ParameterControls(doc, this)) {
    auto* layout = new QVBoxLayout;
    auto* env = new QGroupBox(tr("Environment"));
    auto* ef = new QFormLayout;
    ef->addRow(tr("Lighting"), controls_->combo(Param::LightingMode));
    auto fileRow = [&](Param id, const QString& title, const QString& filter, std::function<void(Project&, const std::string&)> set) {
        auto* box = new QHBoxLayout;
        auto* edit = new FileDropEdit;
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
        controls_->onChange({id}, [this, edit, id] { edit->setText(QString::fromStdString(parameter(id).textOf(doc_->project()))); });
        return box;
    };
    ef->addRow(tr("Probe"), fileRow(Param::ProbePath, tr("Open probe"), tr("HDR probes (*.exr *.hdr *.tif *.tiff)"),
                                    [](Project& p, const std::string& f) {
                                        p.probe.probePath = f;
                                        p.probe.demoSky = false;
                                        p.probe.lightSetPath.clear();
                                        if (p.render.lighting == LightingMode::PointLight) p.render.lighting = LightingMode::LightSet;
                                    }));
    // The demo sky also picks the light-set mode, so it is not a plain bound check box.
    auto* demoSky = new QCheckBox(tr("Demo sky (drag the sun on the preview)"));
    connect(demoSky, &QCheckBox::toggled, this, [this](bool on) {
        doc_->edit(on ? tr("Demo sky") : tr("No demo sky"), [on](Project& p) {
            p.probe.demoSky = on;
            if (on) {
                p.probe.probePath.clear();
                p.probe.lightSetPath.clear();
                if (p.render.lighting == LightingMode::PointLight) p.render.lighting = LightingMode::LightSet;
            }
        });
    });
    ef->addRow(QString(), demoSky);
    QDoubleSpinBox* sunAz = controls_->real(Param::SunAzimuth);
    QDoubleSpinBox* sunEl = controls_->real(Param::SunElevation);
    QDoubleSpinBox* turbidity = controls_->real(Param::Turbidity);
    ef->addRow(tr("Sun azimuth"), sunAz);
    ef->addRow(tr("Sun elevation"), sunEl);
    ef->addRow(tr("Turbidity"), turbidity);
    controls_->onChange({Param::DemoSky}, [this, demoSky, sunAz, sunEl, turbidity] {
        const bool on = doc_->project().probe.demoSky;
        const QSignalBlocker block(demoSky);
        demoSky->setChecked(on);
        for (QWidget* w : std::initializer_list<QWidget*>{sunAz, sunEl, turbidity}) w->setEnabled(on);
    });
    ef->addRow(tr("Light set"), fileRow(Param::LightSetPath, tr("Open light set"), tr("Light sets (*.json *.exr)"),
                                        [](Project& p, const std::string& f) {
                                            p.probe.lightSetPath = f;
                                            if (p.render.lighting == LightingMode::PointLight) p.render.lighting = LightingMode::LightSet;
                                        }));
    QSpinBox* count = controls_->integer(Param::LightCount);
    ef->addRow(tr("Lights"), count);
    controls_->onChange({Param::LightSetPath}, [this, count] { count->setEnabled(doc_->project().probe.lightSetPath.empty()); });
    ef->addRow(tr("Placement"), controls_->combo(Param::Placement));
    ef->addRow(tr("Rotation"), controls_->real(Param::ProbeRotation, true));
    ef->addRow(QString(), controls_->check(Param::Markers, tr("Light markers in the view")));
    ef->addRow(QString(), controls_->check(Param::EnvironmentBackground, tr("Probe as background")));
    preview_ = new ProbePreview;
    ef->addRow(preview_);
    ef->addRow(tr("Preview exposure"), controls_->real(Param::PreviewExposure));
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
        }, UndoId::Sun);
    });

    auto* lightBox = new QGroupBox(tr("Point light"));
    auto* form = new QFormLayout;
    QDoubleSpinBox* distance = controls_->real(Param::LightDistance);
    color_ = new QPushButton;
    form->addRow(tr("Azimuth"), controls_->real(Param::LightAzimuth, true));
    form->addRow(tr("Elevation"), controls_->real(Param::LightElevation));
    form->addRow(QString(), controls_->check(Param::LightIsPoint, tr("Point light (else distant)")));
    form->addRow(tr("Distance"), distance);
    form->addRow(tr("Colour"), color_);
    form->addRow(tr("Ambient"), controls_->real(Param::Ambient));
    form->addRow(tr("Specular"), controls_->real(Param::Specular));
    form->addRow(tr("Shininess"), controls_->real(Param::Shininess));
    lightBox->setLayout(form);
    layout->addWidget(lightBox);
    layout->addStretch();
    setLayout(layout);
    controls_->onChange({Param::LightIsPoint}, [this, distance] { distance->setEnabled(doc_->project().render.light.isPoint); });

    connect(color_, &QPushButton::clicked, this, [this] {
        const glm::vec3 c = doc_->project().render.light.color;
        const float peak = std::max({c.r, c.g, c.b, 1.0f});
        QColor chosen = QColorDialog::getColor(QColor::fromRgbF(c.r / peak, c.g / peak, c.b / peak), this, tr("Light colour"));
        if (!chosen.isValid()) return;
        doc_->edit(tr("Light colour"), [&](Project& p) {
            p.render.light.color = glm::vec3(float(chosen.redF()), float(chosen.greenF()), float(chosen.blueF())) * peak;
        });
    });
    // The style sheet only when the colour changes (it re-polishes the button).
    controls_->onChange({Param::LightColor}, [this] {
        const glm::vec3 l = doc_->project().render.light.color;
        const float peak = std::max({l.r, l.g, l.b, 1.0f});
        const QColor c = QColor::fromRgbF(l.r / peak, l.g / peak, l.b / peak);
        color_->setStyleSheet(QString("background-color: %1").arg(c.name()));
        color_->setText(peak > 1.0f ? QString("× %1").arg(peak, 0, 'g', 3) : QString());
    });
    connect(scheduler_, &Scheduler::probePreviewChanged, this, &ProbePanel::showPreview);
    connect(scheduler_, &Scheduler::environmentChanged, this, &ProbePanel::showPreview);
    controls_->refreshAll();
    showPreview();
}

void ProbePanel::showPreview() {
    const auto env = scheduler_->environment();
    const auto preview = scheduler_->probePreview();
    preview_->setProbe(env ? env->environment.probe : nullptr, env && preview ? preview->image : QImage());
    probeInfo_->setText(env ? env->info : QString());
}

}  // namespace relievo::ui
