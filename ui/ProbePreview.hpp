#pragma once
// The probe preview: the tone-mapped probe with its median-cut regions, always shown at the
// latitude-longitude 2:1 aspect (its height follows its width; any spare room is letterboxed),
// and one dot per light drawn in the preview's own pixels: the more powerful the light, the
// larger (area ∝ power) and the whiter (red → yellow over three decades) its dot, so the
// strongest (the sun) stands out. Hover reads the probe's pixel;
// dragging places the demo sky's sun.
#include "core/image/Image.hpp"
#include "core/lighting/LightSet.hpp"

#include <QColor>
#include <QFrame>
#include <QImage>
#include <QPointF>

#include <memory>
#include <vector>

namespace relievo::ui {

class ProbePreview : public QFrame {
    Q_OBJECT
public:
    explicit ProbePreview(QWidget* parent = nullptr);
    // `probe`: the radiance that hovering reads; `shown`: the picture (null: no probe); `lights`:
    // the lights to mark (null or empty: none).
    void setProbe(std::shared_ptr<const Image> probe, const QImage& shown, std::shared_ptr<const LightSet> lights = {});

    // Where the picture is drawn: the largest 2:1 rectangle of the contents, centred.
    QRect imageRect() const;
    // A direction of the probe's frame on the picture, in [0, 1]²: u from the azimuth (as the
    // median-cut overlay places it), v from the zenith angle.
    static QPointF pictureCoordinates(const glm::dvec3& direction);

    struct Dot {
        QPointF centre;  // widget coordinates
        double radius;   // widget pixels
        QColor colour;
        double relativePower;  // luminance over the strongest light's, in (0, 1]
    };
    // The dots as they are drawn now, weakest first (the strongest is drawn last, on top).
    std::vector<Dot> dots() const;

    bool hasHeightForWidth() const override { return true; }
    int heightForWidth(int width) const override;
    QSize sizeHint() const override;
    QSize minimumSizeHint() const override;

signals:
    void hovered(const QString& readout);
    void dragged(double azimuthDeg, double elevationDeg);

protected:
    void paintEvent(QPaintEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mousePressEvent(QMouseEvent* e) override;

private:
    bool toProbe(const QPoint& at, double& fx, double& fy) const;
    std::shared_ptr<const Image> probe_;
    std::shared_ptr<const LightSet> lights_;
    QImage shown_;
};

}  // namespace relievo::ui
