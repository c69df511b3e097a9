#pragma once
// The probe editor's image view (ui/ProbeEditor.hpp): an HDR photo, a panorama or a mask on
// screen, with the ball circle, the alignment points and the mask brush as overlays.
#include "core/image/Image.hpp"
#include "core/probe/Panorama.hpp"

#include <QImage>
#include <QWidget>

#include <glm/vec2.hpp>

#include <optional>
#include <vector>

namespace relievo::ui {

// Linear × 2^ev → 8-bit sRGB (grey for one channel), NaN and negatives black.
QImage toneMapped(const Image& img, double ev);

// An HDR image (or a 1-channel mask) on screen, tone-mapped by an exposure in EV, with a circle
// overlay (drag inside: move, drag the rim: radius), clickable and draggable points, and a
// brush. Wheel zooms about the cursor.
class ProbeImageView : public QWidget {
    Q_OBJECT
public:
    enum class Mode { None, Circle, Points, Paint };
    explicit ProbeImageView(QWidget* parent = nullptr);
    void setImage(const Image& image);
    const Image& image() const { return image_; }
    void setExposure(double ev);
    void setMode(Mode m) { mode_ = m; }
    Mode mode() const { return mode_; }
    void setCircle(std::optional<BallCircle> c);
    std::optional<BallCircle> circle() const { return circle_; }
    void setPoints(std::vector<glm::dvec2> points);
    void setBrushRadius(double r) { brush_ = r; }
    void setZoom(double z);
    double zoom() const { return zoom_; }
    void resetZoom();
    // Continuous image coordinates (pixel centres at +0.5) ↔ widget coordinates.
    QPointF imageToWidget(glm::dvec2 p) const;
    glm::dvec2 widgetToImage(QPointF p) const;
    QSize sizeHint() const override { return {420, 300}; }

signals:
    void hovered(double x, double y);  // image coordinates under the mouse
    void circleEdited(const relievo::BallCircle& c, bool finished);
    void clicked(double x, double y);  // Points mode: a click away from every point
    void pointDragged(int index, double x, double y, bool finished);
    void painted(double x, double y, bool finished);  // Paint mode: brush dabs, finished on release

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;

private:
    void rebuild();
    double scale() const;
    QPointF origin() const;
    Image image_;
    QImage shown_;
    double ev_ = 0.0, zoom_ = 1.0, brush_ = 10.0;
    QPointF pan_;
    Mode mode_ = Mode::None;
    std::optional<BallCircle> circle_;
    std::vector<glm::dvec2> points_;
    enum class Drag { None, Move, Radius, Point, Paint } drag_ = Drag::None;
    int dragPoint_ = -1;
    glm::dvec2 dragStart_{0.0};
    BallCircle circleStart_;
    bool moved_ = false;
};

}  // namespace relievo::ui
