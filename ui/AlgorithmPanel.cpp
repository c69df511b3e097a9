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
    QComboBox* splitMethod = controls_->combo(Param::SplitMethod);
    QCheckBox* split = controls_->check(Param::SplitView, tr("Split view: compare with"));
    form->addRow(tr("Method"), method);
    form->addRow(QString(), shadows);
    form->addRow(tr("Display"), controls_->combo(Param::Display));
    form->addRow(split, splitMethod);
    form->addRow(tr("Exposure"), controls_->real(Param::Exposure));
    form->addRow(tr("Tone curve"), controls_->combo(Param::ToneMap));
    setLayout(form);
    controls_->onChange({Param::Method, Param::SplitView, Param::SplitMethod}, [this, shadows, splitMethod] {
        const Project& p = doc_->project();
        splitMethod->setEnabled(p.splitView);
        shadows->setEnabled(methodSearches(p.render.method) || (p.splitView && methodSearches(p.splitMethod)));
    });
    controls_->refreshAll();
}

}  // namespace relievo::ui
