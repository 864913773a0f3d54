#pragma once

#include <string>

#include "core/engine/dense_measurement.h"
#include "core/tensor/image.h"

namespace sp::core {

// The exact light transport of a simulated scene, applied without forming T: Apply(p) = T p.
// T is symmetric by construction (except for scenes built to break symmetry on purpose, which
// say so in symmetric()). Implementations are immutable after construction; Apply() may be
// called from several threads at once.
//
//   std::unique_ptr<SceneTransport> s = MakeScene("groove-textured", {.width = 310, .height = 350});
//   Image relit = s->Apply(pattern);   // pattern: rays x 1 (white) or rays x channels
class SceneTransport {
 public:
  virtual ~SceneTransport() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual int channels() const = 0;
  int64_t rays() const { return int64_t(width()) * height(); }
  // The scene's name and a one-line description.
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  // True when T = T^T exactly (reciprocity holds); false for deliberately asymmetric scenes.
  virtual bool symmetric() const { return true; }
  // T p: rays x channels, in units of radiance per unit projector intensity, noise-free.
  virtual Image Apply(const Image& pattern) const = 0;
};

// The dense matrix of a scene, column by column (T e_j), for small sizes (at most 16384 rays).
DenseTransport ToDense(const SceneTransport& scene);

}  // namespace sp::core
