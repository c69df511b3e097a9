#include "ui/AlgorithmPanel.hpp"

#include "core/relief/Method.hpp"
#include "ui/Document.hpp"
#include "ui/ParameterControls.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>

namespace relievo::ui {

AlgorithmPanel::AlgorithmPanel(Document* doc, QWidget* parent)
    : QWidget(parent), doc_(doc), controls_(new ParameterControls(doc, this)) {
    auto* form = new QFormLayout;
    // Row order is the combo boxes' order among the panel's children (tests rely on it):
    // method, display, split method, tone curve.
    QComboBox* method = controls_->combo(Param::Method);
    QCheckBox* shadows = controls_->check(Param::Shadows, tr("Self-shadows"));
    shadows->setToolTip(tr("For the methods that search along the ray"));
    QCheckBox* filtering = controls_->check(Param::Filtering, tr("Filtered lookups (mipmaps)"));
    filtering->setToolTip(tr("Colour, normals and depth read at the level matched to each pixel's footprint, so a "
                             "large map seen whole does not sparkle; off: every lookup reads the full-resolution map"));
    QComboBox* splitMethod = controls_->combo(Param::SplitMethod);
    QCheckBox* split = controls_->check(Param::SplitView, tr("Split view: compare with"));
    QComboBox* display = controls_->combo(Param::Display);
    QDoubleSpinBox* exposure = controls_->real(Param::Exposure);
    QComboBox* tone = controls_->combo(Param::ToneMap);
    method->setToolTip(tr("How the relief is traced: from plain texture mapping through the parallax and search methods "
                          "to cone stepping (a cone method computes its cone map in the background)"));
    split->setToolTip(tr("The right half of the view shows the method chosen here, on the same model and camera"));
    splitMethod->setToolTip(tr("The method shown in the right half of the split view"));
    display->setToolTip(tr("Shaded, albedo, normals (xyz as RGB), depth at the hit (white = top), or hit steps: a heat map "
                           "of each pixel's depth fetches (blue few, red 32 or more); with a model: its triangles over the albedo "
                           "(wireframe), the tangent frame (T as RGB) or the hole mask (white = surface, yellow = hole)"));
    exposure->setToolTip(tr("Exposure of the view, in EV"));
    tone->setToolTip(tr("How radiance maps to the screen: clamp, Reinhard or ACES"));
    form->addRow(tr("Method"), method);
    form->addRow(QString(), shadows);
    form->addRow(QString(), filtering);
    form->addRow(tr("Display"), display);
    form->addRow(split, splitMethod);
    form->addRow(tr("Exposure"), exposure);
    form->addRow(tr("Tone curve"), tone);
    setLayout(form);
    controls_->onChange({Param::Method, Param::SplitView, Param::SplitMethod}, [this, shadows, splitMethod] {
        const Project& p = doc_->project();
        splitMethod->setEnabled(p.splitView);
        shadows->setEnabled(methodSearches(p.render.method) || (p.splitView && methodSearches(p.splitMethod)));
    });
    controls_->refreshAll();
}

}  // namespace relievo::ui
