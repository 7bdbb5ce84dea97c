// view_legend.h — the legend of a debug view (--view) drawn into a rendered image: the cone view's colour bar.
#pragma once
#include <cstdint>

#include "renderer/io/image_io.h"

namespace diffenv {

// The cone view's legend (the half-angle t pi/2 from 0 to 90 degrees through kernel.glsl's turboColor, labelled)
// in a strip along the bottom of `image`, over its pixels (the image keeps its size); other views have none.
// `image` is what the renderer wrote, to be shown with displayForView (no exposure, the clamp curve).
void drawViewLegend(ImageRGBA& image, uint32_t view);

// The height in pixels of that strip for an image `height` pixels high (0 where the image is too small for one).
int viewLegendHeight(int height);

}  // namespace diffenv
