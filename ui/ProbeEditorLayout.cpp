// The probe editor's window: its seven steps' controls, the image view and the pair views, and
// their connections (what they do is in ProbeEditor.cpp).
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

// ---------------------------------------------------------------------------------------------
// ProbeEditor

ProbeEditor::ProbeEditor(Document* doc, JobManager* jobs, QWidget* parent)
    : QWidget(parent, Qt::Window), doc_(doc), jobs_(jobs) {
    setObjectName("probeEditor");
    setWindowTitle(tr("Build Probe from Photos"));
    setAcceptDrops(true);
    resize(1180, 760);

    askOutputPath = [this] {
        return QFileDialog::getSaveFileName(this, tr("Save probe"), QString(), tr("OpenEXR (*.exr)"));
    };
    askMaskPath = [this] { return QFileDialog::getOpenFileName(this, tr("Open blend mask"), QString(), imageFileFilter()); };
    askExposureFiles = [this] {
        return QFileDialog::getOpenFileNames(this, tr("Add exposures"), QString(), imageFileFilter());
    };

    auto* controls = new QWidget;
    auto* cl = new QVBoxLayout(controls);

    // 1. Brackets.
    auto* bracket = new QGroupBox(tr("1. Brackets"));
    auto* bl = new QVBoxLayout(bracket);
    tabs_ = new QTabWidget;
    tabs_->setObjectName("viewTabs");
    for (int v = 0; v < 2; ++v) {
        auto* page = new QWidget;
        auto* pl = new QVBoxLayout(page);
        auto* t = new QTableWidget(0, 3);
        t->setObjectName(QString("exposures%1").arg(v + 1));
        t->setHorizontalHeaderLabels({tr("File"), tr("Time (s)"), tr("EXIF")});
        t->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
        t->setIconSize(QSize(48, 48));
        t->setSelectionBehavior(QAbstractItemView::SelectRows);
        t->setToolTip(tr("The bracket of this view. Type a time in seconds (1/60 or 0.0167) for every exposure, or leave "
                         "every time empty to use the files' EXIF exposure times"));
        t->setMinimumHeight(160);
        connect(t, &QTableWidget::itemChanged, this, [this, v](QTableWidgetItem* it) {
            if (it->column() == 1) timesEdited(v);
        });
        tables_[std::size_t(v)] = t;
        pl->addWidget(t);
        auto* row = new QHBoxLayout;
        auto* add = new QPushButton(tr("Add…"));
        add->setObjectName(QString("addExposures%1").arg(v + 1));
        auto* remove = new QPushButton(tr("Remove"));
        auto* up = new QPushButton(tr("Up"));
        auto* down = new QPushButton(tr("Down"));
        connect(add, &QPushButton::clicked, this, [this, v] { addFiles(v, askExposureFiles()); });
        connect(remove, &QPushButton::clicked, this, [this, v] { removeRows(v); });
        connect(up, &QPushButton::clicked, this, [this, v] { moveRows(v, -1); });
        connect(down, &QPushButton::clicked, this, [this, v] { moveRows(v, +1); });
        for (auto* b : {add, remove, up, down}) row->addWidget(b);
        pl->addLayout(row);
        tabs_->addTab(page, tr("View %1").arg(v + 1));
    }
    connect(tabs_, &QTabWidget::currentChanged, this, [this] { updateView(); });
    bl->addWidget(tabs_);
    auto* form = new QFormLayout;
    response_ = new QComboBox;
    response_->setObjectName("probeResponse");
    response_->addItems({tr("Auto"), tr("Linear"), tr("Recover"), tr("Load file…")});
    response_->setToolTip(tr("Auto: recover the camera response for 8-bit photos, linear otherwise"));
    connect(response_, &QComboBox::activated, this, [this](int i) {
        std::string r = i == 0 ? "auto" : i == 1 ? "linear" : "recover";
        if (i == 3) {
            const QString f = QFileDialog::getOpenFileName(this, tr("Open response curve"), QString(), tr("Response curves (*.json)"));
            if (f.isEmpty()) return refresh();
            r = QFileInfo(f).absoluteFilePath().toStdString();
        }
        editBuild(tr("Probe response"), [r](ProbeBuildInputs& b) { b.response = r; });
    });
    form->addRow(tr("Response"), response_);
    alignExposures_ = new QCheckBox(tr("Align exposures"));
    alignExposures_->setObjectName("probeAlignExposures");
    connect(alignExposures_, &QCheckBox::toggled, this,
            [this](bool on) { editBuild(tr("Align exposures"), [on](ProbeBuildInputs& b) { b.alignExposures = on; }); });
    form->addRow(QString(), alignExposures_);
    width_ = new QSpinBox;
    width_->setObjectName("probeWidth");
    width_->setRange(64, 8192);
    width_->setSingleStep(64);
    width_->setToolTip(tr("The lat-long probe's width (its height is half)"));
    connect(width_, &QSpinBox::editingFinished, this, [this] {
        const int w = width_->value() / 2 * 2;
        editBuild(tr("Probe width"), [w](ProbeBuildInputs& b) { b.width = w; });
    });
    form->addRow(tr("Width"), width_);
    bl->addLayout(form);
    cl->addWidget(bracket);

    // 2–4. Merge, circle, unwrap.
    auto* mergeBox = new QGroupBox(tr("2–4. Merge, ball circle, unwrap"));
    auto* ml = new QVBoxLayout(mergeBox);
    mergeButton_ = new QPushButton(tr("Merge View"));
    mergeButton_->setObjectName("probeMerge");
    mergeButton_->setToolTip(tr("Merge the current view's bracket, fit the ball's circle (drag it to adjust) and unwrap it"));
    connect(mergeButton_, &QPushButton::clicked, this, &ProbeEditor::merge);
    ml->addWidget(mergeButton_);
    auto* refit = new QPushButton(tr("Refit Circle"));
    refit->setObjectName("probeRefit");
    connect(refit, &QPushButton::clicked, this, [this] {
        const int v = currentView();
        if (job_ || !merged_[std::size_t(v)]) return;
        const Image hdr = merged_[std::size_t(v)]->hdr;
        const int id = jobs_->start<BallCircle>(
            tr("Fit ball circle"), [hdr](Progress&) { return fitBallCircle(hdr); },
            [this, alive = alive_, v](BallCircle c) {
                if (!*alive) return;
                jobEnded();
                editBuild(tr("Fit ball circle"), [v, c](ProbeBuildInputs& b) { b.views[std::size_t(v)].circle = c; });
            },
            [this, alive = alive_](QString message) {
                if (!*alive) return;
                jobEnded();
                setError(studioErrorText(message));
            },
            [this, alive = alive_] {
                if (*alive) jobEnded();
            });
        startJob(id, tr("Fit circle"));
    });
    ml->addWidget(refit);
    cl->addWidget(mergeBox);

    // 5. Align.
    auto* alignBox = new QGroupBox(tr("5. Align the views"));
    auto* al = new QFormLayout(alignBox);
    alignMode_ = new QComboBox;
    alignMode_->setObjectName("probeAlignMode");
    alignMode_->addItems({tr("Automatic"), tr("Point pairs")});
    alignMode_->setToolTip(tr("Point pairs: click a feature in view 1's lat-long, then the same in view 2's (two pairs at least)"));
    connect(alignMode_, &QComboBox::activated, this, [this](int i) {
        editBuild(i == 0 ? tr("Automatic alignment") : tr("Align by point pairs"),
                  [i](ProbeBuildInputs& b) { b.automaticAlignment = i == 0; });
    });
    al->addRow(tr("Alignment"), alignMode_);
    clearPairs_ = new QPushButton(tr("Clear Pairs"));
    connect(clearPairs_, &QPushButton::clicked, this, [this] {
        pendingA_.reset();
        editBuild(tr("Clear point pairs"), [](ProbeBuildInputs& b) { b.pairs.clear(); });
    });
    al->addRow(QString(), clearPairs_);
    pairInfo_ = new QLabel;
    pairInfo_->setObjectName("probePairInfo");
    pairInfo_->setWordWrap(true);
    al->addRow(pairInfo_);
    cl->addWidget(alignBox);

    // 6. Mask.
    auto* maskBox = new QGroupBox(tr("6. Blend mask"));
    auto* mk = new QFormLayout(maskBox);
    maskMode_ = new QComboBox;
    maskMode_->setObjectName("probeMaskMode");
    maskMode_->addItems({tr("Proposed"), tr("From file…"), tr("Painted")});
    maskMode_->setToolTip(tr("C: 1 takes view 1, 0 takes view 2. Painted: paint on the Mask view; saved as a PNG next to the project"));
    connect(maskMode_, &QComboBox::activated, this, [this](int i) {
        if (i == 0) {
            mask_ = {};
            editBuild(tr("Proposed blend mask"), [](ProbeBuildInputs& b) { b.maskPath.clear(); });
        } else if (i == 1) {
            const QString f = askMaskPath();
            if (f.isEmpty()) return refresh();
            const std::string path = QFileInfo(f).absoluteFilePath().toStdString();
            mask_ = {};
            editBuild(tr("Blend mask from file"), [path](ProbeBuildInputs& b) { b.maskPath = path; });
        } else {
            mask_ = startingMask();
            maskFrom_ = buildInputs().maskPath;
            if (mask_.empty()) {
                setError(tr("Build the probe (or unwrap both views) before painting its mask"));
                return refresh();
            }
            showStage(Stage::Mask);
        }
        updateView();
    });
    mk->addRow(tr("Mask"), maskMode_);
    brushRadius_ = new QDoubleSpinBox;
    brushRadius_->setObjectName("brushRadius");
    brushRadius_->setRange(1, 500);
    brushRadius_->setValue(12);
    brushRadius_->setSuffix(tr(" px"));
    brushHardness_ = new QDoubleSpinBox;
    brushHardness_->setObjectName("brushHardness");
    brushHardness_->setRange(0, 1);
    brushHardness_->setSingleStep(0.1);
    brushHardness_->setValue(0.5);
    brushTarget_ = new QComboBox;
    brushTarget_->setObjectName("brushTarget");
    brushTarget_->addItems({tr("Toward 1 (view 1)"), tr("Toward 0 (view 2)")});
    mk->addRow(tr("Brush radius"), brushRadius_);
    mk->addRow(tr("Hardness"), brushHardness_);
    mk->addRow(tr("Paint"), brushTarget_);
    connect(brushRadius_, &QDoubleSpinBox::valueChanged, this, [this](double r) { view_->setBrushRadius(r); });
    cl->addWidget(maskBox);

    // 7. Build and use.
    auto* useBox = new QGroupBox(tr("7. Build and use"));
    auto* ul = new QVBoxLayout(useBox);
    buildButton_ = new QPushButton(tr("Build Probe"));
    buildButton_->setObjectName("probeBuild");
    connect(buildButton_, &QPushButton::clicked, this, &ProbeEditor::build);
    useButton_ = new QPushButton(tr("Use as Probe"));
    useButton_->setObjectName("probeUse");
    useButton_->setToolTip(tr("Write the probe (EXR) and light the model with it"));
    connect(useButton_, &QPushButton::clicked, this, &ProbeEditor::useAsProbe);
    cancelButton_ = new QPushButton(tr("Cancel"));
    cancelButton_->setObjectName("probeCancel");
    cancelButton_->setEnabled(false);
    connect(cancelButton_, &QPushButton::clicked, this, &ProbeEditor::cancel);
    progress_ = new QProgressBar;
    progress_->setRange(0, 1000);
    progress_->setValue(0);
    for (QWidget* w : std::initializer_list<QWidget*>{buildButton_, useButton_, cancelButton_, progress_}) ul->addWidget(w);
    cl->addWidget(useBox);
    cl->addStretch();

    auto* scroll = new QScrollArea;
    scroll->setWidget(controls);
    scroll->setWidgetResizable(true);
    scroll->setMinimumWidth(430);
    scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);

    // Right: the image, its controls and the pair views.
    auto* right = new QWidget;
    auto* rl = new QVBoxLayout(right);
    auto* top = new QHBoxLayout;
    stage_ = new QComboBox;
    stage_->setObjectName("probeStage");
    stage_->addItems({tr("Merged photo"), tr("Unwrapped (lat-long)"), tr("Blend mask"), tr("Probe")});
    connect(stage_, &QComboBox::activated, this, [this] { updateView(); });
    top->addWidget(stage_);
    top->addWidget(new QLabel(tr("Exposure")));
    ev_ = new QSlider(Qt::Horizontal);
    ev_->setObjectName("probeExposure");
    ev_->setRange(-120, 120);  // tenths of EV
    ev_->setValue(0);
    evLabel_ = new QLabel("0.0 EV");
    connect(ev_, &QSlider::valueChanged, this, [this](int v) {
        evLabel_->setText(QString("%1 EV").arg(v / 10.0, 0, 'f', 1));
        view_->setExposure(v / 10.0);
        for (auto* p : pairViews_) p->setExposure(v / 10.0);
    });
    top->addWidget(ev_, 1);
    top->addWidget(evLabel_);
    rl->addLayout(top);
    view_ = new ProbeImageView;
    view_->setObjectName("probeImage");
    rl->addWidget(view_, 3);
    readout_ = new QLabel;
    readout_->setObjectName("probeReadout");
    info_ = new QLabel;
    info_->setObjectName("probeInfo");
    info_->setWordWrap(true);
    rl->addWidget(readout_);
    rl->addWidget(info_);
    auto* pairs = new QHBoxLayout;
    for (int v = 0; v < 2; ++v) {
        auto* pv = new ProbeImageView;
        pv->setObjectName(QString("pairView%1").arg(v + 1));
        pv->setMode(ProbeImageView::Mode::Points);
        pv->setToolTip(tr("View %1 unwrapped in its own frame: click features here for point pairs; wheel zooms, drag a point to adjust").arg(v + 1));
        pairViews_[std::size_t(v)] = pv;
        pairs->addWidget(pv);
        connect(pv, &ProbeImageView::hovered, this, [this, v](double x, double y) {
            const Image& img = unwrapped_[std::size_t(v)];
            const int ix = int(std::floor(x)), iy = int(std::floor(y));
            if (ix >= 0 && iy >= 0 && ix < img.width && iy < img.height)
                readout_->setText(QString("view %1 lat-long (%2, %3): %4 %5 %6").arg(v + 1).arg(ix).arg(iy)
                                      .arg(img.at(ix, iy, 0), 0, 'g', 5).arg(img.at(ix, iy, 1), 0, 'g', 5).arg(img.at(ix, iy, 2), 0, 'g', 5));
        });
        connect(pv, &ProbeImageView::clicked, this, [this, v](double x, double y) {
            const ProbeBuildInputs& b = buildInputs();
            if (b.automaticAlignment) return;
            const int w = b.width, h = b.width / 2;
            x = std::clamp(x, 0.0, double(w));
            y = std::clamp(y, 0.0, double(h));
            if (v == 0) {
                pendingA_ = glm::dvec2(x, y);
                updatePairs();
            } else if (pendingA_) {
                const PointPair pair{*pendingA_, {x, y}};
                pendingA_.reset();
                editBuild(tr("Add point pair"), [pair](ProbeBuildInputs& b) { b.pairs.push_back(pair); });
            }
        });
        connect(pv, &ProbeImageView::pointDragged, this, [this, v](int i, double x, double y, bool finished) {
            if (!finished) return;
            const ProbeBuildInputs& b = buildInputs();
            if (i < 0 || std::size_t(i) >= b.pairs.size()) return updatePairs();  // the pending point
            const glm::dvec2 p(std::clamp(x, 0.0, double(b.width)), std::clamp(y, 0.0, double(b.width / 2)));
            editBuild(tr("Move point pair"), [v, i, p](ProbeBuildInputs& bb) {
                (v == 0 ? bb.pairs[std::size_t(i)].a : bb.pairs[std::size_t(i)].b) = p;
            });
        });
    }
    rl->addLayout(pairs, 2);
    auto* fit = new QPushButton(tr("Reset Zoom"));
    fit->setObjectName("probeResetZoom");
    fit->setToolTip(tr("Show the whole images again (the wheel zooms about the cursor)"));
    connect(fit, &QPushButton::clicked, this, [this] {
        view_->resetZoom();
        for (auto* p : pairViews_) p->resetZoom();
    });
    rl->addWidget(fit, 0, Qt::AlignLeft);
    error_ = new QLabel;
    error_->setObjectName("probeError");
    error_->setWordWrap(true);
    error_->setStyleSheet("color: #d33;");
    note_ = new QLabel;
    note_->setObjectName("probeNote");
    note_->setWordWrap(true);
    rl->addWidget(error_);
    rl->addWidget(note_);

    auto* layout = new QHBoxLayout(this);
    layout->addWidget(scroll);
    layout->addWidget(right, 1);

    connect(view_, &ProbeImageView::hovered, this, [this](double x, double y) {
        const Image& img = view_->image();
        const int ix = int(std::floor(x)), iy = int(std::floor(y));
        if (ix < 0 || iy < 0 || ix >= img.width || iy >= img.height) return readout_->clear();
        QString v;
        for (int c = 0; c < std::min(img.channels, 3); ++c) v += QString(" %1").arg(img.at(ix, iy, c), 0, 'g', 5);
        readout_->setText(QString("(%1, %2) linear%3").arg(ix).arg(iy).arg(v));
    });
    connect(view_, &ProbeImageView::circleEdited, this, [this](const BallCircle& c, bool finished) {
        if (!finished) return;
        const int v = currentView();
        editBuild(tr("Move ball circle"), [v, c](ProbeBuildInputs& b) { b.views[std::size_t(v)].circle = c; });
    });
    connect(view_, &ProbeImageView::painted, this, &ProbeEditor::paintMask);

    connect(doc_, &Document::changed, this, [this](const ChangeSet& cs) {
        if (cs.has(Param::ProbeBuild)) refresh();
    });
    connect(doc_, &Document::filePathChanged, this, [this] {
        // Another project (Open, New): what was built from other inputs goes; Save As keeps it.
        if (result_) {
            ProbeBuildInputs a = resultInputs_ ? *resultInputs_ : ProbeBuildInputs(), c = buildInputs();
            a.output = c.output;
            if (!resultInputs_ || !(a == c)) {
                result_.reset();
                resultInputs_.reset();
            }
        }
        cachedChecked_ = false;
        if (isVisible()) loadCachedOutput();
        updateView();
    });
    connect(jobs_, &JobManager::jobProgress, this, [this](int id, double f) {
        if (id == job_) progress_->setValue(int(f * 1000));
    });
    refresh();
}

}  // namespace relievo::ui
