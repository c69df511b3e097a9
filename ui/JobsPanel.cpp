#include "ui/JobsPanel.hpp"

#include "ui/JobManager.hpp"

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
