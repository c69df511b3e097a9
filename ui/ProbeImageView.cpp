#include "ui/ProbeImageView.hpp"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace relievo::ui {

// Through a table (no pow per pixel: a 24-megapixel photo re-exposes in tens of milliseconds).
QImage toneMapped(const Image& img, double ev) {
    if (img.empty()) return {};
    constexpr int lutSize = 4096;
    static const std::vector<uchar> lut = [] {
        std::vector<uchar> t(lutSize + 1);
        for (int i = 0; i <= lutSize; ++i) {
            const double v = double(i) / lutSize;
            const double e = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
            t[std::size_t(i)] = uchar(std::clamp(e * 255.0 + 0.5, 0.0, 255.0));
        }
        return t;
    }();
    QImage out(img.width, img.height, QImage::Format_RGB32);
    const float gain = float(std::exp2(ev)) * lutSize;
    auto enc = [&](float v) {
        v = v * gain;
        if (!(v > 0.0f)) return 0;  // also NaN
        return int(lut[std::size_t(std::min(v, float(lutSize)))]);
    };
    for (int y = 0; y < img.height; ++y) {
        auto* line = reinterpret_cast<QRgb*>(out.scanLine(y));
        for (int x = 0; x < img.width; ++x) {
            const float r = img.at(x, y, 0);
            const float g = img.channels >= 3 ? img.at(x, y, 1) : r;
            const float b = img.channels >= 3 ? img.at(x, y, 2) : r;
            line[x] = qRgb(enc(r), enc(g), enc(b));
        }
    }
    return out;
}

ProbeImageView::ProbeImageView(QWidget* parent) : QWidget(parent) {
    setMouseTracking(true);
    setMinimumSize(200, 120);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void ProbeImageView::setImage(const Image& image) {
    const bool sizeChanged = image.width != image_.width || image.height != image_.height;
    image_ = image;
    if (sizeChanged) {
        zoom_ = 1.0;
        pan_ = {};
    }
    rebuild();
}

void ProbeImageView::setExposure(double ev) {
    ev_ = ev;
    rebuild();
}

void ProbeImageView::rebuild() {
    shown_ = toneMapped(image_, ev_);
    update();
}

void ProbeImageView::setCircle(std::optional<BallCircle> c) {
    circle_ = c;
    update();
}

void ProbeImageView::setPoints(std::vector<glm::dvec2> points) {
    points_ = std::move(points);
    update();
}

void ProbeImageView::setZoom(double z) {
    zoom_ = std::clamp(z, 0.25, 32.0);
    update();
}

void ProbeImageView::resetZoom() {
    zoom_ = 1.0;
    pan_ = {};
    update();
}

double ProbeImageView::scale() const {
    if (image_.empty()) return 1.0;
    return std::min(double(width()) / image_.width, double(height()) / image_.height) * zoom_;
}

QPointF ProbeImageView::origin() const {
    const double s = scale();
    return QPointF((width() - image_.width * s) / 2.0, (height() - image_.height * s) / 2.0) + pan_;
}

QPointF ProbeImageView::imageToWidget(glm::dvec2 p) const {
    const double s = scale();
    return origin() + QPointF(p.x * s, p.y * s);
}

glm::dvec2 ProbeImageView::widgetToImage(QPointF p) const {
    const double s = scale();
    const QPointF q = (p - origin()) / s;
    return {q.x(), q.y()};
}

void ProbeImageView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(40, 40, 40));
    if (shown_.isNull()) return;
    const double s = scale();
    const QPointF o = origin();
    p.drawImage(QRectF(o, QSizeF(image_.width * s, image_.height * s)), shown_);
    p.setRenderHint(QPainter::Antialiasing);
    if (circle_) {
        p.setPen(QPen(QColor(255, 200, 0), 1.5));
        p.drawEllipse(imageToWidget({circle_->cx, circle_->cy}), circle_->radius * s, circle_->radius * s);
        p.drawLine(imageToWidget({circle_->cx - 4 / s, circle_->cy}), imageToWidget({circle_->cx + 4 / s, circle_->cy}));
        p.drawLine(imageToWidget({circle_->cx, circle_->cy - 4 / s}), imageToWidget({circle_->cx, circle_->cy + 4 / s}));
    }
    for (std::size_t i = 0; i < points_.size(); ++i) {
        const QPointF c = imageToWidget(points_[i]);
        p.setPen(QPen(QColor(0, 255, 255), 1.5));
        p.drawEllipse(c, 5, 5);
        p.drawText(c + QPointF(7, -7), QString::number(i + 1));
    }
}

void ProbeImageView::mousePressEvent(QMouseEvent* e) {
    if (image_.empty() || e->button() != Qt::LeftButton) return;
    const glm::dvec2 q = widgetToImage(e->position());
    dragStart_ = q;
    moved_ = false;
    const double s = scale();
    if (mode_ == Mode::Circle && circle_) {
        const double d = std::hypot(q.x - circle_->cx, q.y - circle_->cy);
        circleStart_ = *circle_;
        if (std::abs(d - circle_->radius) * s <= 6.0) drag_ = Drag::Radius;
        else if (d < circle_->radius) drag_ = Drag::Move;
    } else if (mode_ == Mode::Points) {
        dragPoint_ = -1;
        for (std::size_t i = 0; i < points_.size(); ++i)
            if (std::hypot(points_[i].x - q.x, points_[i].y - q.y) * s <= 6.0) dragPoint_ = int(i);
        drag_ = dragPoint_ >= 0 ? Drag::Point : Drag::None;
        if (dragPoint_ < 0) emit clicked(q.x, q.y);
    } else if (mode_ == Mode::Paint) {
        drag_ = Drag::Paint;
        emit painted(q.x, q.y, false);
    }
}

void ProbeImageView::mouseMoveEvent(QMouseEvent* e) {
    if (image_.empty()) return;
    const glm::dvec2 q = widgetToImage(e->position());
    emit hovered(q.x, q.y);
    // A move without the button (the release went to another window) ends nothing and drags nothing.
    if (!(e->buttons() & Qt::LeftButton)) return;
    moved_ = true;
    switch (drag_) {
    case Drag::Move:
        circle_->cx = circleStart_.cx + (q.x - dragStart_.x);
        circle_->cy = circleStart_.cy + (q.y - dragStart_.y);
        update();
        emit circleEdited(*circle_, false);
        break;
    case Drag::Radius:
        circle_->radius = std::max(2.0, std::hypot(q.x - circle_->cx, q.y - circle_->cy));
        update();
        emit circleEdited(*circle_, false);
        break;
    case Drag::Point:
        points_[std::size_t(dragPoint_)] = q;
        update();
        emit pointDragged(dragPoint_, q.x, q.y, false);
        break;
    case Drag::Paint: emit painted(q.x, q.y, false); break;
    case Drag::None: break;
    }
}

void ProbeImageView::mouseReleaseEvent(QMouseEvent* e) {
    if (e->button() != Qt::LeftButton) return;
    const glm::dvec2 q = widgetToImage(e->position());
    const Drag d = drag_;
    drag_ = Drag::None;
    if ((d == Drag::Move || d == Drag::Radius) && circle_) emit circleEdited(*circle_, true);
    else if (d == Drag::Point) emit pointDragged(dragPoint_, q.x, q.y, true);
    else if (d == Drag::Paint) emit painted(q.x, q.y, true);
}

void ProbeImageView::wheelEvent(QWheelEvent* e) {
    if (image_.empty()) return;
    const QPointF at = e->position();
    const glm::dvec2 before = widgetToImage(at);
    setZoom(zoom_ * std::pow(1.0015, e->angleDelta().y()));
    pan_ += at - imageToWidget(before);  // keep the point under the cursor
    update();
    e->accept();
}

}  // namespace relievo::ui
