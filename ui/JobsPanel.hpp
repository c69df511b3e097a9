#pragma once
// The Jobs panel: every background job with its progress, elapsed time and a Cancel button.
#include <QWidget>

class QLabel;
class QVBoxLayout;

namespace relievo::ui {

class JobManager;

class JobsPanel : public QWidget {
    Q_OBJECT
public:
    JobsPanel(JobManager* jobs, QWidget* parent = nullptr);

private:
    void rebuild();
    JobManager* jobs_;
    QVBoxLayout* list_;
    QLabel* empty_;
};

}  // namespace relievo::ui
