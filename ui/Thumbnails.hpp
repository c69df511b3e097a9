#pragma once
// Small pictures of core images for the panels: made on the pool by the scheduler's jobs
// (QImage, not QPixmap, so any thread may make them).
#include "core/image/Image.hpp"

#include <QImage>

namespace relievo::ui {

// About `size` pixels on the longer side, by point sampling.
QImage depthThumbnail(const Image& depth, int size = 128);  // white = high
QImage colourThumbnail(const Image& rgba, int size = 128);  // sRGB; magenta where A says no data
QImage coneThumbnail(const Image& cone, int size = 128);    // square root of the ratio, normalised
// An RGB image in [0, 1] (display-referred) as 8-bit.
QImage displayImage(const Image& rgb);

}  // namespace relievo::ui
