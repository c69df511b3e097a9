#include "ui/ProbePreview.hpp"

#include <QMouseEvent>
#include <QPainter>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace relievo::ui {

namespace {
double luminance(const glm::dvec3& power) { return 0.2125 * power.r + 0.7154 * power.g + 0.0721 * power.b; }

// Over three decades of relative power: dark red (weak) through orange to pale yellow (the
// strongest). Median cut gives its lights about equal energy, so one light far above the rest
// (a sun) is both the largest and the whitest dot.
QColor powerColour(double level) {
    const double t = std::clamp(level, 0.0, 1.0);
    auto mix = [](double a, double b, double f) { return int(std::lround(a + (b - a) * f)); };
    if (t < 0.5) {
        const double f = t / 0.5;
        return QColor(mix(170, 255, f), mix(20, 120, f), mix(20, 20, f));
    }
    const double f = (t - 0.5) / 0.5;
    return QColor(255, mix(120, 250, f), mix(20, 190, f));
}
}  // namespace

ProbePreview::ProbePreview(QWidget* parent) : QFrame(parent) {
    setMouseTracking(true);
    setFrameShape(QFrame::StyledPanel);
    QSizePolicy policy(QSizePolicy::Preferred, QSizePolicy::Preferred);
    policy.setHeightForWidth(true);
    setSizePolicy(policy);
}

void ProbePreview::setProbe(std::shared_ptr<const Image> probe, const QImage& shown, std::shared_ptr<const LightSet> lights) {
    probe_ = std::move(probe);
    lights_ = std::move(lights);
    shown_ = shown;
    update();
}

int ProbePreview::heightForWidth(int width) const {
    const int frame = 2 * frameWidth();
    return std::max(0, width - frame) / 2 + frame;
}

QSize ProbePreview::sizeHint() const { return {256 + 2 * frameWidth(), 128 + 2 * frameWidth()}; }

QSize ProbePreview::minimumSizeHint() const { return {120 + 2 * frameWidth(), 60 + 2 * frameWidth()}; }

QRect ProbePreview::imageRect() const {
    const QRect c = contentsRect();
    int w = c.width(), h = w / 2;
    if (h > c.height()) {
        h = c.height();
        w = 2 * h;
    }
    return QRect(c.x() + (c.width() - w) / 2, c.y() + (c.height() - h) / 2, w, h);
}

QPointF ProbePreview::pictureCoordinates(const glm::dvec3& d) {
    const double theta = std::acos(std::clamp(d.z, -1.0, 1.0));
    const double phi = std::atan2(d.y, -d.x);
    return {phi / (2.0 * std::numbers::pi) + 0.5, theta / std::numbers::pi};
}

std::vector<ProbePreview::Dot> ProbePreview::dots() const {
    std::vector<Dot> out;
    if (!lights_ || lights_->lights.empty() || shown_.isNull()) return out;
    double strongest = 0.0;
    for (const SampledLight& l : lights_->lights) strongest = std::max(strongest, luminance(l.power));
    if (!(strongest > 0.0)) return out;
    const QRectF r = imageRect();
    // Radii follow the preview's size, so the dots stay visible however small it is drawn.
    const double smallest = std::max(1.5, r.width() / 320.0), largest = std::max(4.0, r.width() / 40.0);
    out.reserve(lights_->lights.size());
    for (const SampledLight& l : lights_->lights) {
        const double relative = luminance(l.power) / strongest;
        if (!(relative > 0.0)) continue;
        const double level = std::clamp(1.0 + std::log10(relative) / 3.0, 0.0, 1.0);
        const QPointF uv = pictureCoordinates(l.direction);
        // The dot's area grows with the light's power; its colour with the power's logarithm.
        out.push_back({QPointF(r.x() + uv.x() * r.width(), r.y() + uv.y() * r.height()),
                       smallest + (largest - smallest) * std::sqrt(relative), powerColour(level), relative});
    }
    std::stable_sort(out.begin(), out.end(), [](const Dot& a, const Dot& b) { return a.relativePower < b.relativePower; });
    return out;
}

void ProbePreview::paintEvent(QPaintEvent* e) {
    QFrame::paintEvent(e);
    QPainter p(this);
    const QRect r = imageRect();
    if (shown_.isNull()) {
        p.setPen(palette().color(QPalette::Disabled, QPalette::WindowText));
        p.drawText(r, Qt::AlignCenter, tr("no probe"));
        return;
    }
    p.setRenderHint(QPainter::SmoothPixmapTransform);
    p.drawImage(r, shown_);
    p.setRenderHint(QPainter::Antialiasing);
    p.setClipRect(r);
    const std::vector<Dot> all = dots();
    for (std::size_t i = 0; i < all.size(); ++i) {
        const Dot& d = all[i];
        const bool top = i + 1 == all.size();
        p.setPen(QPen(top ? QColor(255, 255, 255) : QColor(0, 0, 0, 160), top ? 1.5 : 1.0));
        p.setBrush(d.colour);
        p.drawEllipse(d.centre, d.radius, d.radius);
    }
}

bool ProbePreview::toProbe(const QPoint& at, double& fx, double& fy) const {
    if (shown_.isNull()) return false;
    const QRect r = imageRect();
    if (r.isEmpty()) return false;
    fx = double(at.x() - r.x()) / r.width();
    fy = double(at.y() - r.y()) / r.height();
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
