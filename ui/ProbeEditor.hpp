#pragma once
// The probe editor (issue 12): a separate, non-modal window that builds a light probe from
// bracketed mirrored-ball photos, one step after another, every step an undoable edit of
// project.probe.build (lighting.build): brackets per view (files, thumbnails, times), response,
// merge (exposure slider, pixel readout, clipped pixels), the ball circle (fitted, draggable),
// the lat-long unwrap, the alignment (automatic or clicked point pairs), the blend mask
// (proposed, loaded or painted) and "Use as probe" (writes build.output, sets lighting.probe and
// the light-set mode in one undo step). Heavy work runs as JobManager jobs.
#include "core/image/Image.hpp"
#include "core/probe/Hdr.hpp"
#include "core/probe/ProbeBuild.hpp"
#include "ui/ProbeImageView.hpp"

#include <QImage>
#include <QString>
#include <QWidget>

#include <glm/vec2.hpp>

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSlider;
class QSpinBox;
class QTableWidget;
class QTabWidget;

namespace relievo::ui {

class Document;
class JobManager;

class ProbeEditor : public QWidget {
    Q_OBJECT
public:
    ProbeEditor(Document* doc, JobManager* jobs, QWidget* parent = nullptr);
    ~ProbeEditor() override;

    // Dialog hooks (tests replace them): the probe's save path, a mask image, exposure files.
    std::function<QString()> askOutputPath;
    std::function<QString()> askMaskPath;
    std::function<QStringList()> askExposureFiles;

    int currentView() const;
    void setCurrentView(int v);
    void addFiles(int view, const QStringList& files);  // as the Add button and drops do
    void merge();         // the current view: merge, fit the circle, unwrap
    void build();         // the whole pipeline (buildProbe)
    void useAsProbe();    // build if needed, write build.output, use it for lighting
    void cancel();
    bool busy() const { return job_ != 0; }

    // What the editor shows (for tests and the labels).
    const std::optional<MergeResult>& merged(int v) const { return merged_[std::size_t(v)]; }
    const Image& unwrapped(int v) const { return unwrapped_[std::size_t(v)]; }
    const std::optional<ProbeBuildResult>& result() const { return result_; }
    const std::optional<Rotation>& pairRotation() const { return pairRotation_; }
    const Image& mask() const { return mask_; }
    QString errorText() const;
    QString noteText() const;
    ProbeImageView* imageView() const { return view_; }
    ProbeImageView* pairView(int v) const { return pairViews_[std::size_t(v)]; }
    // Which image the main view shows.
    enum class Stage { Merged, Unwrapped, Mask, Probe };
    void showStage(Stage s);

protected:
    void showEvent(QShowEvent* e) override;
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;

private:
    void editBuild(const QString& text, const std::function<void(ProbeBuildInputs&)>& change);
    const ProbeBuildInputs& buildInputs() const;
    void refresh();           // widgets from the project
    void refreshTable(int v);
    void timesEdited(int v);
    void moveRows(int v, int delta);
    void removeRows(int v);
    void readThumbnails(const QStringList& files);
    void unwrap(int v);
    void maybeUnwrap();  // the first view whose unwrap is missing or stale
    void updatePairs();
    void updateView();
    void paintMask(double x, double y, bool finished);
    Image startingMask() const;
    void setError(const QString& message);
    void setNote(const QString& message);
    void startJob(int id, const QString& label);
    void jobEnded();
    void loadCachedOutput();
    QString maskFilePath() const;

    Document* doc_;
    JobManager* jobs_;
    int job_ = 0;
    std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
    std::array<QTableWidget*, 2> tables_{};
    QTabWidget* tabs_;
    QComboBox *response_, *alignMode_, *maskMode_, *stage_, *brushTarget_;
    QCheckBox* alignExposures_;
    QSpinBox* width_;
    QDoubleSpinBox *brushRadius_, *brushHardness_;
    QSlider* ev_;
    QLabel *evLabel_, *readout_, *info_, *error_, *note_, *pairInfo_;
    QProgressBar* progress_;
    QPushButton *mergeButton_, *buildButton_, *useButton_, *cancelButton_, *clearPairs_;
    ProbeImageView* view_;
    std::array<ProbeImageView*, 2> pairViews_{};
    std::array<std::optional<MergeResult>, 2> merged_;
    std::array<Image, 2> unwrapped_;
    std::array<std::optional<BallCircle>, 2> unwrappedCircle_;
    // What each merge was made from (files, times, response, exposure alignment).
    struct MergeKey {
        std::vector<std::string> exposures;
        std::vector<double> times;
        std::string response;
        bool align = false;
        bool operator==(const MergeKey&) const = default;
    };
    MergeKey mergeKey(int v) const;
    std::array<std::optional<MergeKey>, 2> mergedFrom_;
    std::string maskFrom_;  // the file mask_ was read from or saved to (empty: proposed or built)
    std::optional<ProbeBuildResult> result_;
    std::optional<ProbeBuildInputs> resultInputs_;  // what result_ was built from
    std::optional<Rotation> pairRotation_;
    std::optional<glm::dvec2> pendingA_;  // a point clicked in view 1, waiting for its match
    Image mask_;            // the painted / shown mask
    bool painting_ = false;
    bool cachedChecked_ = false;
    struct Thumb {
        QImage icon;
        double exifSeconds = 0;
        QString problem;
    };
    std::map<QString, Thumb> thumbs_;
};

}  // namespace relievo::ui
