#pragma once
// The dock panels. Each shows the document's values and edits them through Document::edit,
// so every change is undoable and marks the project modified.
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QWidget>

#include "core/project/Project.hpp"

#include <functional>
#include <memory>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSpinBox;
class QPushButton;
class QVBoxLayout;

namespace relievo::ui {

class Document;
class JobManager;

// A path field that accepts a dropped file.
class FileDropEdit : public QLineEdit {
    Q_OBJECT
public:
    explicit FileDropEdit(QWidget* parent = nullptr);
signals:
    void fileDropped(const QString& path);

protected:
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;
};

class ModelPanel : public QWidget {
    Q_OBJECT
public:
    // Changes to the inputs (files, invert, normalise) go through `requestModel`, which loads
    // them in the background and commits them to the document only when they loaded.
    using ModelRequest = std::function<void(const QString& text, const std::function<void(Project&)>& change)>;
    ModelPanel(Document* doc, ModelRequest requestModel, QWidget* parent = nullptr);
    void setLoaded(const QImage& depthThumb, const QImage& colorThumb, const QString& info);
    void setConeThumb(const QImage& cones);
    void chooseConeMap();
    void setDepthFile(const QString& path);
    void setColorFile(const QString& path);
    // A depth map and (when not empty) its colour map, as one change.
    void setFiles(const QString& depthPath, const QString& colorPath);
    void chooseDepth();
    void chooseColor();
    // Shows the document's values again (after a load that failed or was cancelled).
    void refresh();

private:
    Document* doc_;
    ModelRequest request_;
    FileDropEdit *depth_, *color_, *cone_;
    QCheckBox *invert_, *normalise_, *tiling_;
    QDoubleSpinBox* depthScale_;
    QLabel *info_, *depthThumb_, *colorThumb_, *coneThumb_;
};

// The probe preview: the tone-mapped probe with its median-cut regions; hover reads the pixel,
// dragging places the demo sky's sun.
class ProbePreview : public QLabel {
    Q_OBJECT
public:
    explicit ProbePreview(QWidget* parent = nullptr);
    void setProbe(std::shared_ptr<const Image> probe, const QImage& shown);
signals:
    void hovered(const QString& readout);
    void dragged(double azimuthDeg, double elevationDeg);

protected:
    void mouseMoveEvent(QMouseEvent* e) override;
    void mousePressEvent(QMouseEvent* e) override;

private:
    bool toProbe(const QPoint& at, double& fx, double& fy) const;
    std::shared_ptr<const Image> probe_;
    QSize shownSize_;
};

class ProbePanel : public QWidget {
    Q_OBJECT
public:
    ProbePanel(Document* doc, QWidget* parent = nullptr);
    // The probe and its overlay once the environment job lands (null probe: none).
    void setPreview(std::shared_ptr<const Image> probe, const QImage& overlay, const QString& info);

private:
    void refresh();
    Document* doc_;
    QComboBox *mode_, *placement_;
    FileDropEdit *probeFile_, *lightSetFile_;
    QCheckBox *demoSky_, *markers_, *background_;
    QDoubleSpinBox *sunAz_, *sunEl_, *turbidity_, *rotation_, *previewExposure_;
    QSpinBox* count_;
    ProbePreview* preview_;
    QLabel *readout_, *probeInfo_;
    QDoubleSpinBox *azimuth_, *elevation_, *distance_, *ambient_, *specular_, *shininess_;
    QCheckBox* point_;
    QPushButton* color_;
};

class AlgorithmPanel : public QWidget {
    Q_OBJECT
public:
    AlgorithmPanel(Document* doc, QWidget* parent = nullptr);

private:
    void refresh();
    Document* doc_;
    QComboBox *method_, *display_, *splitMethod_, *toneMap_;
    QCheckBox *shadows_, *split_;
    QDoubleSpinBox* exposure_;
};

class StepsPanel : public QWidget {
    Q_OBJECT
public:
    StepsPanel(Document* doc, QWidget* parent = nullptr);

private:
    void refresh();
    Document* doc_;
    QSpinBox *linear_, *binary_, *secant_, *iterations_, *cone_;
};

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

// Merge keys: consecutive edits of one control are one undo step.
enum MergeKey {
    KeyDepthScale = 1,
    KeyLightAzimuth,
    KeyLightElevation,
    KeyLightDistance,
    KeyAmbient,
    KeySpecular,
    KeyShininess,
    KeyExposure,
    KeyLinear,
    KeyBinary,
    KeySecant,
    KeyIterations,
    KeyCone,
    KeySun,
    KeyTurbidity,
    KeyProbeRotation,
    KeyLightCount,
    KeyPreviewExposure,
};

}  // namespace relievo::ui
