#include "ui/ProbePreview.hpp"

#include <QMouseEvent>

#include <algorithm>

namespace relievo::ui {

ProbePreview::ProbePreview(QWidget* parent) : QLabel(parent) {
    setMouseTracking(true);
    setMinimumHeight(120);
    setAlignment(Qt::AlignCenter);
    setFrameShape(QFrame::StyledPanel);
    setText(tr("no probe"));
}

void ProbePreview::setProbe(std::shared_ptr<const Image> probe, const QImage& shown) {
    probe_ = std::move(probe);
    if (shown.isNull()) {
        setPixmap(QPixmap());
        setText(tr("no probe"));
        shownSize_ = {};
        return;
    }
    const QImage scaled = shown.scaledToWidth(std::max(200, width() - 8), Qt::SmoothTransformation);
    shownSize_ = scaled.size();
    setPixmap(QPixmap::fromImage(scaled));
}

bool ProbePreview::toProbe(const QPoint& at, double& fx, double& fy) const {
    if (shownSize_.isEmpty()) return false;
    const QPoint origin((width() - shownSize_.width()) / 2, (height() - shownSize_.height()) / 2);
    fx = double(at.x() - origin.x()) / shownSize_.width();
    fy = double(at.y() - origin.y()) / shownSize_.height();
    return fx >= 0 && fx < 1 && fy >= 0 && fy < 1;
}

void ProbePreview::mouseMoveEvent(QMouseEvent* e) {
    double fx, fy;
    if (!toProbe(e->position().toPoint(), fx, fy)) return;
    if (probe_ && !probe_->empty()) {
        const int x = std::min(probe_->width - 1, int(fx * probe_->width)), y = std::min(probe_->height - 1, int(fy * probe_->height));
        emit hovered(tr("pixel (%1, %2): %3  %4  %5").arg(x).arg(y)
                         .arg(probe_->at(x, y, 0), 0, 'g', 4).arg(probe_->at(x, y, 1), 0, 'g', 4).arg(probe_->at(x, y, 2), 0, 'g', 4));
    }
    if (e->buttons() & Qt::LeftButton) emit dragged((fx - 0.5) * 360.0, (0.5 - fy) * 180.0);
}

void ProbePreview::mousePressEvent(QMouseEvent* e) {
    double fx, fy;
    if (e->button() == Qt::LeftButton && toProbe(e->position().toPoint(), fx, fy)) emit dragged((fx - 0.5) * 360.0, (0.5 - fy) * 180.0);
}

}  // namespace relievo::ui
