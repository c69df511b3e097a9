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
    QComboBox* lighting = controls_->combo(Param::LightingMode);
    lighting->setToolTip(tr("Point light: the single light below. Probe lights: the probe's median-cut lights, with soft "
                            "self-shadows. SH9 irradiance: fast, unshadowed."));
    ef->addRow(tr("Lighting"), lighting);
    auto fileRow = [&](Param id, const QString& title, const QString& filter, const QString& tip,
                       std::function<void(Project&, const std::string&)> set) {
        auto* box = new QHBoxLayout;
        auto* edit = new FileDropEdit;
        edit->setToolTip(tip);
        auto* browse = new QToolButton;
        browse->setText(QStringLiteral("…"));
        browse->setToolTip(tr("Choose a file"));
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
    ef->addRow(tr("Probe"), fileRow(Param::ProbePath, tr("Open probe"), tr("HDR probes (*.exr *.hdr *.tif *.tiff)") + QStringLiteral(";;") + imageFileFilter(),
                                    tr("A latitude-longitude HDR probe (EXR, .hdr, float TIFF), twice as wide as tall; "
                                       "drop one here"),
                                    [](Project& p, const std::string& f) {
                                        p.probe.probePath = f;
                                        p.probe.demoSky = false;
                                        p.probe.lightSetPath.clear();
                                        if (p.render.lighting == LightingMode::PointLight) p.render.lighting = LightingMode::LightSet;
                                    }));
    // The demo sky also picks the light-set mode, so it is not a plain bound check box.
    auto* demoSky = new QCheckBox(tr("Demo sky (drag the sun on the preview)"));
    demoSky->setToolTip(tr("A procedural clear sky instead of a probe file; place its sun below or by dragging on the preview"));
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
    sunAz->setToolTip(tr("Demo sky: the sun's azimuth"));
    sunEl->setToolTip(tr("Demo sky: the sun's elevation above the horizon"));
    turbidity->setToolTip(tr("Demo sky: haze (2 clear, 10 hazy)"));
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
                                        tr("A saved light set (relievo-cli lights) used instead of sampling the probe"),
                                        [](Project& p, const std::string& f) {
                                            p.probe.lightSetPath = f;
                                            if (p.render.lighting == LightingMode::PointLight) p.render.lighting = LightingMode::LightSet;
                                        }));
    QSpinBox* count = controls_->integer(Param::LightCount);
    count->setToolTip(tr("How many median-cut lights the probe is sampled into (computed in the background)"));
    ef->addRow(tr("Lights"), count);
    controls_->onChange({Param::LightSetPath}, [this, count] { count->setEnabled(doc_->project().probe.lightSetPath.empty()); });
    // Many-light shadows (ALGORITHMS.md §11): how the lights' self-shadows are found, and which
    // faint lights are left out.
    QComboBox* shadowMethod = controls_->combo(Param::ShadowMethod);
    shadowMethod->setObjectName("shadowMethod");
    shadowMethod->setItemText(shadowMethod->findData(int(ShadowMethod::March)), tr("Ray-marched"));
    shadowMethod->setItemText(shadowMethod->findData(int(ShadowMethod::Horizon)), tr("Horizon map"));
    shadowMethod->setToolTip(tr("How the lights' self-shadows are found. Ray-marched: a shadow ray per light and pixel "
                                "(exact to the method's steps; slower with more lights). Horizon map: one lookup per pixel "
                                "shared by all lights, from a map computed once per depth map in the background (see Jobs) "
                                "and cached; ray-marched until it is ready. Needs a searching method and self-shadows on."));
    ef->addRow(tr("Shadows"), shadowMethod);
    QDoubleSpinBox* cutoff = controls_->real(Param::LightCutoff);
    cutoff->setObjectName("lightCutoff");
    cutoff->setSpecialValueText(tr("0 (keep all)"));
    cutoff->setToolTip(tr("Leaves out the lights fainter than this fraction of the brightest light, with their shadow "
                          "rays (0 keeps all). Under a sky with a sun, 0.05 drops the faint sky lights and changes "
                          "little. Lights below the surface's horizon are always left out."));
    ef->addRow(tr("Light cutoff"), cutoff);
    controls_->onChange({Param::LightingMode}, [this, shadowMethod, cutoff] {
        const bool lightSet = doc_->project().render.lighting == LightingMode::LightSet;
        shadowMethod->setEnabled(lightSet);
        cutoff->setEnabled(lightSet);
    });
    QComboBox* placement = controls_->combo(Param::Placement);
    placement->setToolTip(tr("Floor: the surface faces the zenith. Wall: it faces the horizon at the probe's centre column"));
    ef->addRow(tr("Placement"), placement);
    QDoubleSpinBox* rotation = controls_->real(Param::ProbeRotation, true);
    rotation->setToolTip(tr("Turns the probe about its vertical axis"));
    ef->addRow(tr("Rotation"), rotation);
    QCheckBox* markers = controls_->check(Param::Markers, tr("Light markers in the view"));
    markers->setToolTip(tr("Draws each light as a small sphere around the model, coloured by its light and sized by its power"));
    ef->addRow(QString(), markers);
    QCheckBox* background = controls_->check(Param::EnvironmentBackground, tr("Probe as background"));
    background->setToolTip(tr("Shows the probe where there is no relief"));
    ef->addRow(QString(), background);
    preview_ = new ProbePreview;
    preview_->setToolTip(tr("The probe at its preview exposure, its median-cut regions and one dot per light (larger and "
                            "whiter: more power). Hover reads a pixel; drag to place the demo sky's sun."));
    ef->addRow(preview_);
    QDoubleSpinBox* previewExposure = controls_->real(Param::PreviewExposure);
    previewExposure->setToolTip(tr("The preview's own exposure (EV); the view's is in the Algorithm panel"));
    ef->addRow(tr("Preview exposure"), previewExposure);
    // Text that changes (hover readout, the environment's notes) wraps inside the panel's width
    // and never widens the dock.
    auto infoLabel = [] {
        auto* l = new QLabel;
        l->setWordWrap(true);
        l->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
        l->setMinimumWidth(60);
        return l;
    };
    readout_ = infoLabel();
    readout_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    readout_->setObjectName("probeReadout");
    probeInfo_ = infoLabel();
    probeInfo_->setObjectName("probeInfo");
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
    distance->setToolTip(tr("The point light's distance from the model's centre, in plane widths"));
    color_->setToolTip(tr("The light's colour; '× n' when it is brighter than white"));
    color_->setObjectName("lightColour");
    auto tip = [](QWidget* w, const QString& text) {
        w->setToolTip(text);
        return w;
    };
    form->addRow(tr("Azimuth"), tip(controls_->real(Param::LightAzimuth, true), tr("Direction toward the light, about the vertical")));
    form->addRow(tr("Elevation"), tip(controls_->real(Param::LightElevation), tr("Direction toward the light, above the plane")));
    form->addRow(QString(), tip(controls_->check(Param::LightIsPoint, tr("Point light (else distant)")),
                                tr("A point light at the distance below; otherwise a distant (directional) light")));
    form->addRow(tr("Distance"), distance);
    form->addRow(tr("Colour"), color_);
    form->addRow(tr("Ambient"), tip(controls_->real(Param::Ambient), tr("The material's ambient term")));
    form->addRow(tr("Specular"), tip(controls_->real(Param::Specular), tr("The material's specular strength")));
    form->addRow(tr("Shininess"), tip(controls_->real(Param::Shininess), tr("The specular exponent: higher is a smaller highlight")));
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
    preview_->setProbe(env ? env->environment.probe : nullptr, env && preview ? preview->image : QImage(),
                       env ? env->environment.lights : nullptr);
    // Paths are one long word: a zero-width space after each separator lets them wrap.
    QString info = env ? env->info : QString();
    info.replace(QLatin1Char('/'), QStringLiteral("/\u200b"));
    probeInfo_->setText(info);
}

}  // namespace relievo::ui
