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

QImage thumbnailOf(const Image& img) {
    const QImage full = toneMapped(img, 0.0);
    return full.scaled(48, 48, Qt::KeepAspectRatio, Qt::SmoothTransformation);
}

QString formatSeconds(double s) {
    if (s <= 0) return {};
    if (s < 1.0 && std::abs(1.0 / s - std::round(1.0 / s)) < 1e-6) return QString("1/%1").arg(std::round(1.0 / s));
    return QString::number(s, 'g', 8);
}

std::optional<double> parseSeconds(QString t) {
    t = t.trimmed();
    if (t.endsWith('s')) t.chop(1);
    t = t.trimmed();
    bool ok = false;
    double v = 0;
    if (const int slash = t.indexOf('/'); slash > 0) {
        bool ok2 = false;
        const double n = t.left(slash).toDouble(&ok), d = t.mid(slash + 1).toDouble(&ok2);
        ok = ok && ok2 && d != 0;
        v = ok ? n / d : 0;
    } else {
        v = t.toDouble(&ok);
    }
    if (!ok || !std::isfinite(v) || v <= 0) return {};
    return v;
}

std::int64_t mtimeOf(const std::string& path) {
    const QFileInfo fi(QString::fromStdString(path));
    return fi.exists() ? fi.lastModified().toMSecsSinceEpoch() : -1;
}

}  // namespace

ProbeEditor::~ProbeEditor() {
    *alive_ = false;  // jobs that finish later find no editor
    if (job_) jobs_->cancel(job_);
}

const ProbeBuildInputs& ProbeEditor::buildInputs() const { return doc_->project().probe.build; }

void ProbeEditor::editBuild(const QString& text, const std::function<void(ProbeBuildInputs&)>& change) {
    doc_->edit(text, [&](Project& p) { change(p.probe.build); });
}

int ProbeEditor::currentView() const { return tabs_->currentIndex(); }
void ProbeEditor::setCurrentView(int v) { tabs_->setCurrentIndex(v); }

QString ProbeEditor::errorText() const { return error_->text(); }
QString ProbeEditor::noteText() const { return note_->text(); }
void ProbeEditor::setError(const QString& m) { error_->setText(m); }
void ProbeEditor::setNote(const QString& m) { note_->setText(m); }

void ProbeEditor::showStage(Stage s) {
    stage_->setCurrentIndex(int(s));
    updateView();
}

void ProbeEditor::refresh() {
    const ProbeBuildInputs& b = buildInputs();
    for (int v = 0; v < 2; ++v) refreshTable(v);
    {
        const QSignalBlocker b1(response_), b2(alignExposures_), b3(width_), b4(alignMode_), b5(maskMode_);
        response_->setCurrentIndex(b.response == "auto" ? 0 : b.response == "linear" ? 1 : b.response == "recover" ? 2 : 3);
        response_->setItemText(3, response_->currentIndex() == 3 ? QFileInfo(QString::fromStdString(b.response)).fileName() : tr("Load file…"));
        alignExposures_->setChecked(b.alignExposures);
        width_->setValue(b.width);
        alignMode_->setCurrentIndex(b.automaticAlignment ? 0 : 1);
        if (!b.maskPath.empty()) maskMode_->setCurrentIndex(maskMode_->currentIndex() == 2 ? 2 : 1);
        else if (maskMode_->currentIndex() == 1 || (maskMode_->currentIndex() == 2 && mask_.empty())) maskMode_->setCurrentIndex(0);
    }
    // Merges of other files, times or response are stale, and so are their unwraps.
    for (int v = 0; v < 2; ++v)
        if (merged_[std::size_t(v)] && (!mergedFrom_[std::size_t(v)] || *mergedFrom_[std::size_t(v)] != mergeKey(v))) {
            merged_[std::size_t(v)].reset();
            mergedFrom_[std::size_t(v)].reset();
            unwrapped_[std::size_t(v)] = {};
        }
    // A painted mask follows lighting.build.maskPath (undo of a stroke goes back to the last file).
    if (!mask_.empty() && maskFrom_ != b.maskPath) {
        mask_ = {};
        maskFrom_.clear();
        if (!b.maskPath.empty() && maskMode_->currentIndex() == 2) {
            mask_ = startingMask();
            maskFrom_ = b.maskPath;
        }
    }
    // Unwraps made with another circle or width are stale.
    for (int v = 0; v < 2; ++v) {
        const auto& c = b.views[std::size_t(v)].circle;
        const Image& u = unwrapped_[std::size_t(v)];
        if (!u.empty() && (u.width != b.width || !c || !unwrappedCircle_[std::size_t(v)] ||
                           c->cx != unwrappedCircle_[std::size_t(v)]->cx || c->cy != unwrappedCircle_[std::size_t(v)]->cy ||
                           c->radius != unwrappedCircle_[std::size_t(v)]->radius)) {
            unwrapped_[std::size_t(v)] = {};
        }
    }
    updatePairs();
    updateView();
    maybeUnwrap();
}

ProbeEditor::MergeKey ProbeEditor::mergeKey(int v) const {
    const ProbeBuildInputs& b = buildInputs();
    const ProbeViewInputs& view = b.views[std::size_t(v)];
    return {view.exposures, view.times, b.response, b.alignExposures};
}

void ProbeEditor::maybeUnwrap() {
    if (job_) return;
    for (int v = 0; v < 2; ++v)
        if (merged_[std::size_t(v)] && buildInputs().views[std::size_t(v)].circle && unwrapped_[std::size_t(v)].empty()) return unwrap(v);
}

void ProbeEditor::refreshTable(int v) {
    QTableWidget* t = tables_[std::size_t(v)];
    const ProbeViewInputs& view = buildInputs().views[std::size_t(v)];
    const QSignalBlocker block(t);
    t->setRowCount(int(view.exposures.size()));
    for (std::size_t i = 0; i < view.exposures.size(); ++i) {
        const QString path = QString::fromStdString(view.exposures[i]);
        auto* name = new QTableWidgetItem(QFileInfo(path).fileName());
        name->setToolTip(path);
        name->setFlags(name->flags() & ~Qt::ItemIsEditable);
        auto* time = new QTableWidgetItem(view.times.empty() ? QString() : formatSeconds(view.times[i]));
        auto* exif = new QTableWidgetItem;
        exif->setFlags(exif->flags() & ~Qt::ItemIsEditable);
        if (auto it = thumbs_.find(path); it != thumbs_.end()) {
            name->setIcon(QIcon(QPixmap::fromImage(it->second.icon)));
            exif->setText(it->second.exifSeconds > 0 ? formatSeconds(it->second.exifSeconds) : tr("none"));
            if (!it->second.problem.isEmpty()) exif->setToolTip(it->second.problem);
        }
        t->setItem(int(i), 0, name);
        t->setItem(int(i), 1, time);
        t->setItem(int(i), 2, exif);
        t->setRowHeight(int(i), 52);
    }
}

void ProbeEditor::timesEdited(int v) {
    QTableWidget* t = tables_[std::size_t(v)];
    std::vector<double> times;
    int empty = 0;
    for (int r = 0; r < t->rowCount(); ++r) {
        const QString text = t->item(r, 1) ? t->item(r, 1)->text().trimmed() : QString();
        if (text.isEmpty()) {
            ++empty;
            continue;
        }
        const auto s = parseSeconds(text);
        if (!s) return setError(tr("View %1, %2: '%3' is not an exposure time in seconds (e.g. 1/60 or 0.5)")
                                    .arg(v + 1).arg(t->item(r, 0)->text(), text));
        times.push_back(*s);
    }
    if (empty != 0 && empty != t->rowCount()) {
        setNote(tr("View %1: type a time for every exposure (or none, to use EXIF)").arg(v + 1));
        return;
    }
    setError({});
    editBuild(tr("Exposure times"), [v, times](ProbeBuildInputs& b) { b.views[std::size_t(v)].times = times; });
}

void ProbeEditor::addFiles(int v, const QStringList& files) {
    if (files.isEmpty()) return;
    std::vector<std::string> add;
    for (const QString& f : files) add.push_back(QFileInfo(f).absoluteFilePath().toStdString());
    editBuild(tr("Add exposures"), [v, add](ProbeBuildInputs& b) {
        ProbeViewInputs& view = b.views[std::size_t(v)];
        view.exposures.insert(view.exposures.end(), add.begin(), add.end());
        view.times.clear();  // times follow the files: typed again, or from EXIF
        view.circle.reset();
    });
    readThumbnails(files);
}

void ProbeEditor::removeRows(int v) {
    QTableWidget* t = tables_[std::size_t(v)];
    std::vector<int> rows;
    for (const QModelIndex& i : t->selectionModel()->selectedRows()) rows.push_back(i.row());
    if (rows.empty()) return;
    std::sort(rows.rbegin(), rows.rend());
    editBuild(tr("Remove exposures"), [v, rows](ProbeBuildInputs& b) {
        ProbeViewInputs& view = b.views[std::size_t(v)];
        for (int r : rows) {
            if (std::size_t(r) >= view.exposures.size()) continue;
            view.exposures.erase(view.exposures.begin() + r);
            if (std::size_t(r) < view.times.size()) view.times.erase(view.times.begin() + r);
        }
        view.circle.reset();
    });
}

void ProbeEditor::moveRows(int v, int delta) {
    QTableWidget* t = tables_[std::size_t(v)];
    const int r = t->currentRow(), to = r + delta;
    if (r < 0 || to < 0 || to >= t->rowCount()) return;
    editBuild(tr("Reorder exposures"), [v, r, to](ProbeBuildInputs& b) {
        ProbeViewInputs& view = b.views[std::size_t(v)];
        std::swap(view.exposures[std::size_t(r)], view.exposures[std::size_t(to)]);
        if (view.times.size() == view.exposures.size()) std::swap(view.times[std::size_t(r)], view.times[std::size_t(to)]);
    });
    t->setCurrentCell(to, 0);
}

void ProbeEditor::readThumbnails(const QStringList& files) {
    struct Read {
        std::vector<std::pair<QString, Thumb>> thumbs;
    };
    std::vector<std::string> paths;
    for (const QString& f : files) paths.push_back(QFileInfo(f).absoluteFilePath().toStdString());
    jobs_->start<Read>(
        tr("Read exposures"),
        [paths](Progress& progress) {
            Read r;
            for (std::size_t i = 0; i < paths.size(); ++i) {
                if (progress.cancelled()) throw Cancelled();
                Thumb t;
                try {
                    const ExposureImage e = readExposure(paths[i]);
                    t.exifSeconds = e.exposure.seconds;
                    t.icon = thumbnailOf(e.image);
                } catch (const std::exception& ex) {
                    t.problem = QString::fromStdString(ex.what());
                    try {
                        t.icon = thumbnailOf(readExposure(paths[i], 1.0).image);
                    } catch (const std::exception&) {
                    }
                }
                r.thumbs.emplace_back(QString::fromStdString(paths[i]), std::move(t));
                progress.report(double(i + 1) / double(paths.size()));
            }
            return r;
        },
        [this, alive = alive_](Read r) {
            if (!*alive) return;
            for (auto& [p, t] : r.thumbs) thumbs_[p] = std::move(t);
            for (int v = 0; v < 2; ++v) refreshTable(v);
        });
}

void ProbeEditor::startJob(int id, const QString& label) {
    job_ = id;
    progress_->setValue(0);
    progress_->setFormat(label + " %p%");
    cancelButton_->setEnabled(true);
    for (QPushButton* b : {mergeButton_, buildButton_, useButton_}) b->setEnabled(false);
}

void ProbeEditor::jobEnded() {
    job_ = 0;
    cancelButton_->setEnabled(false);
    for (QPushButton* b : {mergeButton_, buildButton_, useButton_}) b->setEnabled(true);
}

void ProbeEditor::cancel() {
    if (job_) jobs_->cancel(job_);
}

void ProbeEditor::merge() {
    if (job_) return;
    const int v = currentView();
    const ProbeBuildInputs b = buildInputs();
    const ProbeViewInputs view = b.views[std::size_t(v)];
    if (view.exposures.size() < 2) return setError(tr("View %1: add at least two exposures").arg(v + 1));
    if (!view.times.empty() && view.times.size() != view.exposures.size())
        return setError(tr("View %1: type a time for every exposure (or none)").arg(v + 1));
    setError({});
    struct Merged {
        MergeResult merge;
        std::optional<BallCircle> fitted;
        QString fitProblem;
    };
    const std::string firstView0 = b.views[0].exposures.empty() ? std::string() : b.views[0].exposures.front();
    const int id = jobs_->start<Merged>(
        tr("Merge view %1").arg(v + 1),
        [view, b, v](Progress& progress) {
            auto read = [&b](const ProbeViewInputs& in) {
                std::vector<ExposureImage> series;
                for (std::size_t i = 0; i < in.exposures.size(); ++i)
                    series.push_back(readExposure(in.exposures[i], in.times.empty() ? std::optional<double>() : in.times[i]));
                if (b.alignExposures) alignExposures(series);
                return series;
            };
            std::vector<ExposureImage> series = read(view);
            progress.report(0.2);
            // As buildProbe: the response is decided, and recovered, from view 1 (one camera).
            std::vector<ExposureImage> first;
            if (v == 1 && b.views[0].exposures.size() >= 2 && (b.response == "auto" || b.response == "recover")) first = read(b.views[0]);
            const std::vector<ExposureImage>& decider = first.empty() ? series : first;
            std::optional<ResponseCurve> curve;
            const bool eightBit = !decider.front().linear && decider.front().bitsPerChannel <= 8;
            if (b.response == "recover" || (b.response == "auto" && eightBit)) curve = recoverResponse(decider);
            else if (b.response != "linear" && b.response != "auto") curve = loadResponse(b.response);
            Merged m;
            m.merge = mergeExposures(series, curve ? &*curve : nullptr, &progress);
            try {
                m.fitted = fitBallCircle(m.merge.hdr);
            } catch (const std::exception& e) {
                m.fitProblem = QString::fromStdString(e.what());
            }
            return m;
        },
        [this, alive = alive_, v, key = mergeKey(v)](Merged m) {
            if (!*alive) return;
            jobEnded();
            merged_[std::size_t(v)] = std::move(m.merge);
            mergedFrom_[std::size_t(v)] = key;
            unwrapped_[std::size_t(v)] = {};
            const MergeResult& mr = *merged_[std::size_t(v)];
            QString info = tr("View %1 merged: %2×%3, %4 clipped pixels").arg(v + 1).arg(mr.hdr.width).arg(mr.hdr.height).arg(mr.clippedPixels);
            for (const std::string& w : mr.warnings) info += "\n" + QString::fromStdString(w);
            if (!m.fitProblem.isEmpty()) info += "\n" + tr("circle: %1 — drag one on the photo").arg(m.fitProblem);
            info_->setText(info);
            showStage(Stage::Merged);
            const auto& circle = buildInputs().views[std::size_t(v)].circle;
            if (!circle && m.fitted) {
                const BallCircle c = *m.fitted;
                editBuild(tr("Fit ball circle"), [v, c](ProbeBuildInputs& b) { b.views[std::size_t(v)].circle = c; });
            } else if (!circle) {
                // No fit: an inscribed circle to drag from.
                BallCircle c{mr.hdr.width / 2.0, mr.hdr.height / 2.0, std::min(mr.hdr.width, mr.hdr.height) / 2.0 - 1};
                editBuild(tr("Ball circle"), [v, c](ProbeBuildInputs& b) { b.views[std::size_t(v)].circle = c; });
            }
            updateView();
            maybeUnwrap();
        },
        [this, alive = alive_, v](QString message) {
            if (!*alive) return;
            jobEnded();
            setError(tr("Merge of view %1 failed: %2").arg(v + 1).arg(studioErrorText(message)));
        },
        [this, alive = alive_]() {
            if (!*alive) return;
            jobEnded();
            setNote(tr("Merge cancelled"));
        });
    startJob(id, tr("Merge"));
}

void ProbeEditor::unwrap(int v) {
    if (job_ || !merged_[std::size_t(v)]) return;
    const ProbeBuildInputs& b = buildInputs();
    if (!b.views[std::size_t(v)].circle) return;
    const Image hdr = merged_[std::size_t(v)]->hdr;
    PanoramaOptions o;
    o.width = b.width;
    o.height = b.width / 2;
    o.circle = b.views[std::size_t(v)].circle;
    const std::optional<BallCircle> circle = o.circle;
    const int id = jobs_->start<Image>(
        tr("Unwrap view %1").arg(v + 1),
        [hdr, o](Progress& progress) { return convertPanorama(hdr, PanoramaFormat::Ball, PanoramaFormat::LatLong, o, &progress); },
        [this, alive = alive_, v, circle](Image img) {
            if (!*alive) return;
            jobEnded();
            unwrapped_[std::size_t(v)] = std::move(img);
            unwrappedCircle_[std::size_t(v)] = circle;
            updatePairs();
            updateView();
            maybeUnwrap();
        },
        [this, alive = alive_, v](QString message) {
            if (!*alive) return;
            jobEnded();
            setError(tr("Unwrap of view %1 failed: %2").arg(v + 1).arg(studioErrorText(message)));
        },
        [this, alive = alive_] {
            if (*alive) jobEnded();
        });
    startJob(id, tr("Unwrap"));
}

void ProbeEditor::updatePairs() {
    const ProbeBuildInputs& b = buildInputs();
    for (int v = 0; v < 2; ++v) {
        ProbeImageView* pv = pairViews_[std::size_t(v)];
        if (pv->image().width != unwrapped_[std::size_t(v)].width || pv->image().pixels != unwrapped_[std::size_t(v)].pixels)
            pv->setImage(unwrapped_[std::size_t(v)]);
        std::vector<glm::dvec2> pts;
        for (const PointPair& p : b.pairs) pts.push_back(v == 0 ? p.a : p.b);
        if (v == 0 && pendingA_) pts.push_back(*pendingA_);
        pv->setPoints(pts);
        pv->setMode(b.automaticAlignment ? ProbeImageView::Mode::None : ProbeImageView::Mode::Points);
    }
    pairRotation_.reset();
    QString text;
    if (b.automaticAlignment) {
        text = result_ && resultInputs_ ? tr("Automatic: %1 inliers, residual rms %2°, max %3°")
                                              .arg(result_->rotation.inliers)
                                              .arg(result_->rotation.rmsResidualDegrees, 0, 'f', 3)
                                              .arg(result_->rotation.maxResidualDegrees, 0, 'f', 3)
                                        : tr("Automatic (SIFT + RANSAC) when the probe is built");
    } else if (b.pairs.size() < 2) {
        text = tr("%1 pair(s): click a feature in view 1, then the same feature in view 2 (two pairs at least)").arg(b.pairs.size());
        if (pendingA_) text += tr(" — now click it in view 2");
    } else {
        try {
            pairRotation_ = rotationFromPairs(b.pairs, b.width, b.width / 2);
            text = tr("%1 pairs: residual rms %2°, max %3° (%4 used)")
                       .arg(b.pairs.size())
                       .arg(pairRotation_->rmsResidualDegrees, 0, 'f', 3)
                       .arg(pairRotation_->maxResidualDegrees, 0, 'f', 3)
                       .arg(pairRotation_->inliers);
        } catch (const std::exception& e) {
            text = studioErrorText(QString::fromStdString(e.what()));
        }
        if (pendingA_) text += tr(" — now click it in view 2");
    }
    pairInfo_->setText(text);
}

void ProbeEditor::updateView() {
    const int v = currentView();
    const Stage s = Stage(stage_->currentIndex());
    const ProbeBuildInputs& b = buildInputs();
    static const Image none;
    const Image* img = &none;
    std::optional<BallCircle> circle;
    ProbeImageView::Mode mode = ProbeImageView::Mode::None;
    switch (s) {
    case Stage::Merged:
        if (merged_[std::size_t(v)]) img = &merged_[std::size_t(v)]->hdr;
        else if (result_ && !result_->merged[std::size_t(v)].empty()) img = &result_->merged[std::size_t(v)];
        circle = b.views[std::size_t(v)].circle;
        mode = ProbeImageView::Mode::Circle;
        break;
    case Stage::Unwrapped:
        img = &unwrapped_[std::size_t(v)];
        if (img->empty() && result_) img = &result_->views[std::size_t(v)];
        break;
    case Stage::Mask:
        img = !mask_.empty() ? &mask_ : result_ ? &result_->mask : &none;
        if (maskMode_->currentIndex() == 2) mode = ProbeImageView::Mode::Paint;
        break;
    case Stage::Probe:
        if (result_) img = &result_->probe;
        break;
    }
    // Compared, not copied: a copy of a large photo per refresh would stall the window.
    if (view_->image().width != img->width || view_->image().height != img->height || view_->image().pixels != img->pixels)
        view_->setImage(*img);
    view_->setCircle(circle);
    view_->setMode(mode);
    view_->setBrushRadius(brushRadius_->value());
}

void ProbeEditor::build() {
    if (job_) return;
    const ProbeBuildInputs b = buildInputs();
    if (b.empty()) return setError(tr("Add the exposures of view 1 first"));
    setError({});
    const int id = jobs_->start<ProbeBuildResult>(
        tr("Build probe"), [b](Progress& progress) { return buildProbe(b, &progress); },
        [this, alive = alive_, b](ProbeBuildResult r) {
            if (!*alive) return;
            jobEnded();
            result_ = std::move(r);
            resultInputs_ = b;
            for (int v = 0; v < 2; ++v)
                if (!result_->merged[std::size_t(v)].empty() && !merged_[std::size_t(v)]) {
                    MergeResult m;
                    m.hdr = result_->merged[std::size_t(v)];
                    m.clipMask = result_->clipMasks[std::size_t(v)];
                    merged_[std::size_t(v)] = std::move(m);
                    mergedFrom_[std::size_t(v)] = MergeKey{b.views[std::size_t(v)].exposures, b.views[std::size_t(v)].times, b.response,
                                                           b.alignExposures};
                }
            if (maskMode_->currentIndex() != 2) mask_ = {};
            QStringList lines;
            for (const auto& n : result_->notes) lines << QString::fromStdString(n);
            for (const auto& w : result_->warnings) lines << tr("warning: %1").arg(QString::fromStdString(w));
            info_->setText(lines.join('\n'));
            showStage(Stage::Probe);
            updatePairs();
        },
        [this, alive = alive_](QString message) {
            if (!*alive) return;
            jobEnded();
            setError(tr("Build failed: %1").arg(studioErrorText(message)));
        },
        [this, alive = alive_]() {
            if (!*alive) return;
            jobEnded();
            setNote(tr("Build cancelled"));
        });
    startJob(id, tr("Build probe"));
}

void ProbeEditor::useAsProbe() {
    if (job_) return;
    ProbeBuildInputs b = buildInputs();
    if (b.empty()) return setError(tr("Add the exposures of view 1 first"));
    std::string output = b.output;
    if (output.empty()) {
        const QString f = askOutputPath();
        if (f.isEmpty()) return;
        QString path = QFileInfo(f).absoluteFilePath();
        if (!path.endsWith(".exr", Qt::CaseInsensitive)) path += ".exr";
        output = path.toStdString();
    }
    b.output = output;
    setError({});
    // The probe as built from the project's inputs (a painted mask is on disk already).
    std::optional<ProbeBuildResult> reuse;
    if (result_ && resultInputs_) {
        ProbeBuildInputs a = *resultInputs_, c = b;
        a.output.clear();
        c.output.clear();
        if (a == c && !painting_) reuse = result_;
    }
    const int id = jobs_->start<ProbeBuildResult>(
        tr("Build probe"),
        [b, reuse, output](Progress& progress) {
            ProbeBuildResult r = reuse ? *reuse : buildProbe(b, &progress);
            writeImage(output, r.probe, {PixelFormat::Float, {"R", "G", "B"}});
            return r;
        },
        [this, alive = alive_, b, output](ProbeBuildResult r) {
            if (!*alive) return;
            jobEnded();
            result_ = std::move(r);
            resultInputs_ = b;
            doc_->edit(tr("Use as probe"), [output](Project& p) {
                p.probe.build.output = output;
                p.probe.probePath = output;
                p.probe.demoSky = false;
                p.probe.lightSetPath.clear();
                p.render.lighting = LightingMode::LightSet;
            });
            setNote(tr("Probe written to %1 and used for lighting").arg(QDir::toNativeSeparators(QString::fromStdString(output))));
            showStage(Stage::Probe);
        },
        [this, alive = alive_](QString message) {
            if (!*alive) return;
            jobEnded();
            setError(tr("Use as probe failed: %1").arg(studioErrorText(message)));
        },
        [this, alive = alive_]() {
            if (!*alive) return;
            jobEnded();
            setNote(tr("Cancelled"));
        });
    startJob(id, tr("Build probe"));
}

void ProbeEditor::loadCachedOutput() {
    cachedChecked_ = true;
    if (result_) return;
    const ProbeBuildInputs& b = buildInputs();
    if (b.output.empty()) return;
    const std::int64_t out = mtimeOf(b.output);
    if (out < 0) return;
    std::vector<std::string> inputs;
    for (const auto& v : b.views) inputs.insert(inputs.end(), v.exposures.begin(), v.exposures.end());
    if (!b.maskPath.empty()) inputs.push_back(b.maskPath);
    if (b.response != "auto" && b.response != "linear" && b.response != "recover") inputs.push_back(b.response);
    for (const std::string& i : inputs)
        if (mtimeOf(i) > out) {
            setNote(tr("The saved probe is older than its inputs: Build to recompute it"));
            return;
        }
    try {
        ProbeBuildResult r;
        r.probe = readImage(b.output);
        result_ = std::move(r);  // no resultInputs_: shown, not reused
        setNote(tr("Showing the saved probe %1 (newer than its inputs); Build recomputes it")
                    .arg(QDir::toNativeSeparators(QString::fromStdString(b.output))));
        showStage(Stage::Probe);
    } catch (const std::exception& e) {
        setError(studioErrorText(QString::fromStdString(e.what())));
    }
}

void ProbeEditor::showEvent(QShowEvent* e) {
    QWidget::showEvent(e);
    if (!cachedChecked_) loadCachedOutput();
}

void ProbeEditor::dragEnterEvent(QDragEnterEvent* e) {
    if (!FileDropEdit::checkDrop(e->mimeData(), 64).files.isEmpty()) e->acceptProposedAction();
}

void ProbeEditor::dropEvent(QDropEvent* e) {
    const FileDropEdit::DropCheck check = FileDropEdit::checkDrop(e->mimeData(), 64);
    if (!check.refusal.isEmpty()) return setError(check.refusal);
    addFiles(currentView(), check.files);
    e->acceptProposedAction();
}

}  // namespace relievo::ui
