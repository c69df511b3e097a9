#include "ui/JobsPanel.hpp"

#include "ui/JobManager.hpp"
#include "ui/Scheduler.hpp"

#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>

namespace relievo::ui {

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

void JobsPanel::setScheduler(Scheduler* scheduler) {
    if (scheduler_) disconnect(scheduler_, nullptr, this, nullptr);
    scheduler_ = scheduler;
    if (scheduler_) connect(scheduler_, &Scheduler::productStateChanged, this, &JobsPanel::rebuild);
    rebuild();
}

namespace {
QString productLabel(JobKind kind) {
    switch (kind) {
    case JobKind::Model: return JobsPanel::tr("Model");
    case JobKind::Normals: return JobsPanel::tr("Normals");
    case JobKind::RelaxedCones: return JobsPanel::tr("Cone map (relaxed)");
    case JobKind::ConservativeCones: return JobsPanel::tr("Cone map (conservative)");
    case JobKind::Environment: return JobsPanel::tr("Environment");
    case JobKind::ProbePreview: return JobsPanel::tr("Probe preview");
    case JobKind::Macro: return JobsPanel::tr("Model mesh");
    case JobKind::Horizon: return JobsPanel::tr("Horizon map");
    }
    return {};
}
}  // namespace

void JobsPanel::rebuild() {
    while (QLayoutItem* item = list_->takeAt(0)) {
        if (QWidget* w = item->widget()) {
            w->setParent(nullptr);  // gone now: not painted (nor grabbed), not found by findChild
            w->deleteLater();
        }
        delete item;
    }
    bool anyStopped = false;
    if (scheduler_) {
        for (JobKind kind : {JobKind::Model, JobKind::Normals, JobKind::RelaxedCones, JobKind::ConservativeCones,
                             JobKind::Environment, JobKind::ProbePreview, JobKind::Macro, JobKind::Horizon}) {
            const ProductState state = scheduler_->state(kind);
            if (state != ProductState::Cancelled && state != ProductState::Failed) continue;
            anyStopped = true;
            auto* row = new QWidget;
            auto* h = new QHBoxLayout(row);
            h->setContentsMargins(0, 0, 0, 0);
            auto* label = new QLabel(state == ProductState::Cancelled
                                         ? tr("%1: cancelled").arg(productLabel(kind))
                                         : tr("%1: failed: %2").arg(productLabel(kind), scheduler_->failure(kind)));
            label->setWordWrap(true);
            auto* compute = new QToolButton;
            compute->setText(tr("Compute"));
            compute->setObjectName(QString("compute%1").arg(int(kind)));
            connect(compute, &QToolButton::clicked, this, [this, kind] {
                if (scheduler_) scheduler_->compute(kind);
            });
            h->addWidget(label, 1);
            h->addWidget(compute);
            list_->addWidget(row);
        }
    }
    empty_->setVisible(jobs_->jobs().empty() && !anyStopped);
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
        cancel->setToolTip(tr("Stop this job; what is shown stays as it was"));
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
