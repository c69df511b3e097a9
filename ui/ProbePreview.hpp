#pragma once
// The probe preview: the tone-mapped probe with its median-cut regions; hover reads the pixel,
// dragging places the demo sky's sun.
#include "core/image/Image.hpp"

#include <QLabel>

#include <memory>

namespace relievo::ui {

class ProbePreview : public QLabel {
    Q_OBJECT
public:
    explicit ProbePreview(QWidget* parent = nullptr);
    // `probe`: the radiance that hovering reads; `shown`: the picture (null: no probe).
    void setProbe(std::shared_ptr<const Image> probe, const QImage& shown);
signals:
    void hovered(const QString& readout);
    void dragged(double azimuthDeg, double elevationDeg);

protected:
    void mouseMoveEvent(QMouseEvent* e) override;
    void mousePressEvent(QMouseEvent* e) override;

private:
    bool toProbe(const QPoint& at, double& fx, double& fy) const;
    std::shared_ptr<const Image> probe_;
    QSize shownSize_;
};

}  // namespace relievo::ui
