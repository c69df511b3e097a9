#pragma once
// The Probe panel: the lighting mode, the environment's source (probe file, demo sky, saved
// light set), the median cut's light count, placement, the preview, and the point light with
// the material.
#include <QWidget>

class QCheckBox;
class QLabel;
class QPushButton;
class QSpinBox;

namespace relievo::ui {

class Document;
class FileDropEdit;
class ParameterControls;
class ProbePreview;
class Scheduler;

class ProbePanel : public QWidget {
    Q_OBJECT
public:
    ProbePanel(Document* doc, Scheduler* scheduler, QWidget* parent = nullptr);

private:
    void showPreview();
    Document* doc_;
    Scheduler* scheduler_;
    ParameterControls* controls_;
    ProbePreview* preview_;
    QLabel *readout_, *probeInfo_;
    QPushButton* color_;
};

}  // namespace relievo::ui
