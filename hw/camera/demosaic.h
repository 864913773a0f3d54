#pragma once

#include "core/tensor/image.h"
#include "hw/camera/frame.h"

namespace sp::hw {

// Bilinear demosaicing of a Bayer mosaic, for any of the four colour filter layouts. Each
// channel at each pixel is the kernel-weighted mean of the samples of that channel in its 3 x 3
// neighbourhood: kernel 1-2-1 (outer product) for R and B, the 4-neighbour cross for G; weights
// are renormalised at the image border. For the RGGB layout this is the virtual lab's
// core::BayerDemosaic. Being linear, it sums: the demosaiced images of disjoint projector
// patterns add up to the demosaiced floodlit image. Pure functions, callable from any thread.

// A raw mosaic frame (channels == 1, cfa != kNone, width and height >= 2) to an RGB frame;
// metadata is kept, `saturated` still counts raw samples. Throws std::invalid_argument otherwise.
Frame Demosaic(const Frame& mosaic);

// The same on an image over the sensor (width * height rows, 1 column), with the per-sample
// noise variance propagated as sum(w^2 var) / (sum w)^2 (samples independent; the correlation
// the interpolation creates between neighbours is not represented). `variance` may be null
// (then `rgb_variance` is left alone); either output may be null.
void DemosaicImage(const core::Image& mosaic, const core::Image* variance, int width, int height,
                   Cfa cfa, core::Image* rgb, core::Image* rgb_variance);

}  // namespace sp::hw
