#pragma once

// A small mirror-array rig over the lightfield-3x3 scene, and a calibration of it.

#include <memory>

#include "core/calib/calibration_session.h"
#include "core/calib/mirror_rig.h"
#include "core/lab/scenes.h"

namespace sp::test {

// The lightfield-3x3 scene at size x size rays (3 x 3 tiles), built once per size and shared.
inline std::shared_ptr<const sp::core::SceneTransport> LightfieldScene(int size) {
  static std::shared_ptr<const sp::core::SceneTransport> cached;
  static int cached_size = 0;
  if (!cached || cached_size != size) {
    sp::core::SceneOptions o;
    o.width = size;
    o.height = size;
    cached = sp::core::MakeScene("lightfield-3x3", o);
    cached_size = size;
  }
  return cached;
}

// The mirror array's calibration target (a white board filling the nine views), cached likewise.
inline std::shared_ptr<const sp::core::SceneTransport> TargetScene(int size) {
  static std::shared_ptr<const sp::core::SceneTransport> cached;
  static int cached_size = 0;
  if (!cached || cached_size != size) {
    cached = sp::core::MakeMirrorArrayTarget(size, size, 3);
    cached_size = size;
  }
  return cached;
}

inline sp::core::CalibrationOptions OptionsFor(int size) {
  sp::core::CalibrationOptions o;
  o.ray_width = size;
  o.ray_height = size;
  return o;
}

}  // namespace sp::test
