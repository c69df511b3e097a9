#pragma once
// The Model panel: the images (depth, colour, exported cone map) with a clear button each, the
// depth channel with the chosen file's layout, how depth is read, depth scale and tiling, what
// was loaded (size, bits, range, thumbnails) and where the cone maps stand (computing,
// cancelled, failed, with a Compute button). Changes of the images or of how they are read go
// through Scheduler::requestModel: they load in the background and reach the document, as one
// undo step, only once loaded.
#include "core/image/ImageIO.hpp"
#include "core/project/Parameters.hpp"

#include <QStringList>
#include <QWidget>

#include <functional>
#include <optional>

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;
class QToolButton;

namespace relievo::ui {

class Document;
class FileDropEdit;
class ParameterControls;
class Scheduler;

class ModelPanel : public QWidget {
    Q_OBJECT
public:
    ModelPanel(Document* doc, Scheduler* scheduler, QWidget* parent = nullptr);

    // The file dialog: title, filter, whether several files may be chosen; returns the chosen
    // files (none: cancelled). Replaceable, so that tests answer it.
    std::function<QStringList(const QString& title, const QString& filter, bool several)> askForFiles;

    void chooseDepth();  // one file, or a depth map and its colour map
    void chooseColor();
    void chooseConeMap();
    void setDepthFile(const QString& path);
    void setColorFile(const QString& path);
    // A new depth map and (when not empty) its colour map, as one change. Everything else about
    // the model starts from its defaults (no colour map unless given here, no inversion, the
    // automatic channel, no normal map or cone map of the previous depth map); the file shown
    // already is reloaded with its settings.
    void setFiles(const QString& depthPath, const QString& colorPath);
    // The depth channel ("" = automatic), for the depth file the channel box shows.
    void setChannel(const QString& channel);
    void clearDepth();
    void clearColor();
    void clearConeMap();
    // The macrostructure (the "Macrostructure" group). Choosing a geometry image or a mesh
    // clears the other and the demo model (whose maps then become the demo wall's); one undo
    // step each. A mesh that names a base-colour texture gets it as colour map when the mesh
    // lands and no colour map is set (an undo step of its own, "Use the mesh's texture").
    void chooseGeometry();
    void chooseMesh();
    void setGeometryFile(const QString& path);
    void setMeshFile(const QString& path);
    void clearMacro();
    // The macrostructure line: "Plane", "building…", Macro::info() or why it failed.
    QString macroInfo() const;

    // What the channel box lists: the document's depth file, or the file of a load that failed
    // (a colour image: the user picks its depth channel there).
    QString channelFile() const;
    // The last refusal or failure the panel shows (empty when none).
    QString notice() const;

signals:
    // A message for the status bar (a refused drop); load failures come as Scheduler::failed.
    void message(const QString& text);

private:
    struct Probe {
        QString path;
        std::optional<ImageInfo> info;
        QString error;
    };
    void showInputs();
    void showModel();
    void showCones();
    void showMacro();
    void useMeshTexture();
    void showNotice(const QString& text);
    void probeChannelFile();
    void showChannels();
    void takeDrop(const QStringList& files);
    Document* doc_;
    Scheduler* scheduler_;
    ParameterControls* controls_;
    FileDropEdit *depth_, *color_, *cone_;
    QToolButton *clearDepth_, *clearColor_, *clearCone_;
    QComboBox* channel_;
    QLabel* layout_;
    QCheckBox *invert_, *normalise_;
    QLabel *notice_, *info_, *depthThumb_, *colorThumb_, *coneThumb_, *coneState_;
    QPushButton* computeCones_;
    FileDropEdit *geometry_, *mesh_;
    QToolButton *clearGeometry_, *clearMesh_;
    QWidget *triangleSize_, *adaptiveError_;
    QLabel* macroInfo_;
    // The mesh and maps a mesh's texture was offered for (once each: a cleared colour map stays so).
    QString textureOfferedFor_;
    Probe probe_;
    int probeGeneration_ = 0;
};

// Which of two chosen files is the depth map and which its colour map, by their names
// ("…colour…", "…albedo…" is the colour map; "…depth…", "…height…" the depth map); in the
// given order when the names do not tell.
std::pair<QString, QString> depthAndColour(const QStringList& files);

}  // namespace relievo::ui
