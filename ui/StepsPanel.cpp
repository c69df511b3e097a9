#include "ui/StepsPanel.hpp"

#include "core/relief/Method.hpp"
#include "ui/Document.hpp"
#include "ui/ParameterControls.hpp"

#include <QCheckBox>
#include <QFormLayout>
#include <QPushButton>
#include <QSpinBox>

namespace relievo::ui {

StepsPanel::StepsPanel(Document* doc, QWidget* parent) : QWidget(parent), doc_(doc), controls_(new ParameterControls(doc, this)) {
    auto* form = new QFormLayout;
    QSpinBox* linear = controls_->integer(Param::StepsLinear);
    QSpinBox* binary = controls_->integer(Param::StepsBinary);
    QSpinBox* secant = controls_->integer(Param::StepsSecant);
    QSpinBox* iterations = controls_->integer(Param::StepsIterations);
    QSpinBox* cone = controls_->integer(Param::StepsCone);
    QCheckBox* adaptive = controls_->check(Param::StepsAdaptive, tr("More linear steps toward grazing views"));
    QSpinBox* grazing = controls_->integer(Param::StepsLinearGrazing);
    adaptive->setToolTip(tr("Linear steps grow from Linear (seen straight down) to Linear (grazing) as the view "
                            "flattens (mixed by |V·N|); off: Linear at every angle, as the benchmarks use"));
    grazing->setToolTip(tr("Linear steps of a ray along the plane, with adaptive steps on"));
    cone->setToolTip(tr("Cone steps (cone, cone-secant, cone-conservative)"));
    linear->setToolTip(tr("Linear search steps (linear, relief, interval; the cone methods' fallback)"));
    binary->setToolTip(tr("Binary halvings (binary, relief)"));
    secant->setToolTip(tr("Secant steps (interval)"));
    iterations->setToolTip(tr("Parallax iterations (iterative parallax)"));
    form->addRow(tr("Linear"), linear);
    form->addRow(QString(), adaptive);
    form->addRow(tr("Linear (grazing)"), grazing);
    form->addRow(tr("Binary"), binary);
    form->addRow(tr("Secant"), secant);
    form->addRow(tr("Parallax iterations"), iterations);
    form->addRow(tr("Cone"), cone);
    auto* reset = new QPushButton(tr("Restore defaults"));
    reset->setToolTip(tr("Back to the default step counts of every kind"));
    form->addRow(QString(), reset);
    setLayout(form);
    connect(reset, &QPushButton::clicked, this, [this] {
        doc_->edit(tr("Restore default steps"), [](Project& p) {
            p.render.steps = StepCounts{};
            p.render.adaptiveSteps = RenderSettings{}.adaptiveSteps;
            p.render.grazingLinearSteps = RenderSettings{}.grazingLinearSteps;
        });
    });
    // Grey out the kinds of step that neither shown method uses.
    controls_->onChange({Param::Method, Param::SplitView, Param::SplitMethod, Param::StepsAdaptive}, [=, this] {
        const Project& p = doc_->project();
        auto used = [&](StepKind k) { return methodUses(p.render.method, k) || (p.splitView && methodUses(p.splitMethod, k)); };
        linear->setEnabled(used(StepKind::Linear));
        adaptive->setEnabled(used(StepKind::Linear));
        grazing->setEnabled(used(StepKind::Linear) && p.render.adaptiveSteps);
        binary->setEnabled(used(StepKind::Binary));
        secant->setEnabled(used(StepKind::Secant));
        iterations->setEnabled(used(StepKind::Iterations));
        cone->setEnabled(used(StepKind::Cone));
    });
    controls_->refreshAll();
}

}  // namespace relievo::ui
