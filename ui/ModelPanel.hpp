#pragma once
// The Model panel: the images (depth, colour, exported cone map), how depth is read, depth scale
// and tiling, and what was loaded (size, bits, range, thumbnails). Changes of the images or of
// how they are read go through Scheduler::requestModel: they load in the background and reach
// the document only once loaded.
#include "core/project/Parameters.hpp"

#include <QWidget>

class QCheckBox;
class QDoubleSpinBox;
class QLabel;

namespace relievo::ui {

class Document;
class FileDropEdit;
class ParameterControls;
class Scheduler;

class ModelPanel : public QWidget {
    Q_OBJECT
public:
    ModelPanel(Document* doc, Scheduler* scheduler, QWidget* parent = nullptr);
    void chooseDepth();
    void chooseColor();
    void chooseConeMap();
    void setDepthFile(const QString& path);
    void setColorFile(const QString& path);
    // A depth map and (when not empty) its colour map, as one change.
    void setFiles(const QString& depthPath, const QString& colorPath);

private:
    void showModel();
    void showCones();
    Document* doc_;
    Scheduler* scheduler_;
    ParameterControls* controls_;
    FileDropEdit *depth_, *color_, *cone_;
    QCheckBox *invert_, *normalise_;
    QLabel *info_, *depthThumb_, *colorThumb_, *coneThumb_;
};

}  // namespace relievo::ui
