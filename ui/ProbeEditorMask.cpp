// The probe editor's blend mask: the mask a stroke starts from, where painted masks are saved,
// and painting a stroke (one file and one undo step per stroke).
#include "ui/ProbeEditor.hpp"

#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"
#include "core/probe/Align.hpp"
#include "core/probe/Panorama.hpp"
#include "ui/Document.hpp"
#include "ui/FileDropEdit.hpp"
#include "ui/JobManager.hpp"
#include "ui/StatusText.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMimeData>
#include <QMouseEvent>
#include <QPainter>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSlider>
#include <QSpinBox>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace relievo::ui {

namespace {

// A new file per stroke (base-1.png, base-2.png …): every stroke is its own undo step, and undo
// goes back to the previous file, which is still there.
QString uniqueMaskName(const QDir& dir, const QString& base) {
    for (int i = 1;; ++i) {
        const QString f = dir.filePath(QString("%1-%2.png").arg(base).arg(i));
        if (!QFileInfo::exists(f)) return f;
    }
}

}  // namespace

Image ProbeEditor::startingMask() const {
    const ProbeBuildInputs& b = buildInputs();
    const int w = b.width, h = b.width / 2;
    if (!mask_.empty() && mask_.width == w) return mask_;
    if (!b.maskPath.empty()) {
        try {
            Image m = readImage(b.maskPath);
            if (m.width == w && m.height == h) {
                Image c(w, h, 1);
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x)
                        c.at(x, y) = m.channels >= 3 ? 0.2125f * m.at(x, y, 0) + 0.7154f * m.at(x, y, 1) + 0.0721f * m.at(x, y, 2) : m.at(x, y, 0);
                return c;
            }
        } catch (const std::exception&) {
        }
    }
    if (result_ && result_->mask.width == w && result_->mask.channels == 1) return result_->mask;
    glm::dmat3 r(1.0);
    if (result_ && resultInputs_) r = result_->rotation.r;
    else if (pairRotation_) r = pairRotation_->r;
    else return {};
    const glm::dvec3 forward(-1, 0, 0);
    return proposeBlendMask(w, h, forward, r * forward);
}

QString ProbeEditor::maskFilePath() const {
    const QString project = doc_->filePath();
    if (!project.isEmpty()) {
        const QFileInfo fi(project);
        return uniqueMaskName(fi.absoluteDir(), fi.completeBaseName() + "-probe-mask");
    }
    const ProbeBuildInputs& b = buildInputs();
    const std::string anchor = !b.output.empty() ? b.output : b.views[0].exposures.empty() ? std::string() : b.views[0].exposures.front();
    if (anchor.empty()) return {};
    return uniqueMaskName(QFileInfo(QString::fromStdString(anchor)).absoluteDir(), "probe-mask");
}

void ProbeEditor::paintMask(double x, double y, bool finished) {
    if (mask_.empty()) return;
    const double radius = brushRadius_->value(), hard = brushHardness_->value();
    const float target = brushTarget_->currentIndex() == 0 ? 1.0f : 0.0f;
    const int x0 = std::max(0, int(std::floor(x - radius))), x1 = std::min(mask_.width - 1, int(std::ceil(x + radius)));
    const int y0 = std::max(0, int(std::floor(y - radius))), y1 = std::min(mask_.height - 1, int(std::ceil(y + radius)));
    for (int py = y0; py <= y1; ++py)
        for (int px = x0; px <= x1; ++px) {
            // The lat-long wraps in x; the brush does not (a dab near the seam paints one side).
            const double d = std::hypot(px + 0.5 - x, py + 0.5 - y) / radius;
            if (d >= 1.0) continue;
            double wgt = 1.0;
            if (d > hard) {
                const double t = (d - hard) / std::max(1e-6, 1.0 - hard);
                wgt = 1.0 - t * t * (3 - 2 * t);
            }
            float& c = mask_.at(px, py);
            c = float(c + (target - c) * wgt);
        }
    painting_ = true;
    if (Stage(stage_->currentIndex()) == Stage::Mask) view_->setImage(mask_);
    if (!finished) return;
    painting_ = false;
    const QString path = maskFilePath();
    if (path.isEmpty()) return setError(tr("Save the project first: the painted mask is saved next to it"));
    try {
        writeImage(path.toStdString(), mask_, {PixelFormat::UInt16});
    } catch (const std::exception& e) {
        return setError(studioErrorText(QString::fromStdString(e.what())));
    }
    if (result_ && resultInputs_ && !result_->views[1].empty()) {
        try {
            result_->probe = blendProbes(result_->views[0], result_->views[1], mask_);
            result_->mask = mask_;
        } catch (const std::exception&) {
        }
    }
    const std::string p = path.toStdString();
    maskFrom_ = p;
    editBuild(tr("Paint blend mask"), [p](ProbeBuildInputs& b) { b.maskPath = p; });
    setNote(tr("Mask saved to %1").arg(QDir::toNativeSeparators(path)));
}

}  // namespace relievo::ui
