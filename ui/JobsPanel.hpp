#pragma once
// The Jobs panel: every background job with its progress, elapsed time and a Cancel button,
// and (given the scheduler) every product whose job was cancelled or failed, with a Compute
// button: a cancel stays until the user asks again.
#include <QPointer>
#include <QWidget>

class QLabel;
class QVBoxLayout;

namespace relievo::ui {

class JobManager;
class Scheduler;

class JobsPanel : public QWidget {
    Q_OBJECT
public:
    JobsPanel(JobManager* jobs, QWidget* parent = nullptr);
    // Lists the scheduler's cancelled and failed products too.
    void setScheduler(Scheduler* scheduler);

private:
    void rebuild();
    JobManager* jobs_;
    QPointer<Scheduler> scheduler_;
    QVBoxLayout* list_;
    QLabel* empty_;
};

}  // namespace relievo::ui
