#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/engine/dense_measurement.h"
#include "core/engine/measurement.h"
#include "core/source/acquisition_source.h"

namespace sp::app {

// Where a scene comes from on the command line: a .npy file (with its ray image size) or the
// name of a built-in virtual-lab scene (with the size to build it at).
struct SceneSpec {
  std::string scene;       // FILE.npy or a built-in name
  int width = 0;           // --width, or from --size
  int height = 0;          // --height, or from --size
  std::string size;        // --size WxH
  int channels = 3;        // built-in scenes: 1 (grey) or 3 (RGB)
};

// How a dense .npy transport is measured: Gaussian noise, absolute or relative to the
// brightest floodlit pixel, and whether a non-symmetric matrix is symmetrised.
struct DenseNoise {
  double sigma = 0;
  double relative = 0;
  bool symmetrize = false;
  double symmetry_tolerance = core::kSymmetryTolerance;
};

// True when `path` is a name followed by `extension` (".png"): "a.png" yes, ".png" and "a.jpg" no.
bool HasExtension(const std::string& path, const std::string& extension);

// True for a .npy path, false for a built-in scene name.
bool IsNpy(const std::string& scene);

// Parses "WxH" into width and height; throws a sentence naming the option and the value when
// malformed.
void ParseSize(const std::string& text, int* width, int* height, const std::string& option = "--size");

// Names of the built-in scenes, in catalogue order.
std::vector<std::string> BuiltInSceneNames();

// A factory of fresh measurements of a scene; every call gives the same seed and noise, so
// several methods can run on one scene. The options map onto a core::SourceSpec, built once
// (BuildSource): a .npy file is read, checked for symmetry, and measured as a dense matrix with
// `noise`; a built-in scene is measured through the virtual lab's camera model (its own noise;
// `noise` must then be zero). `log` (optional) hears the noise level a relative noise gives; a
// symmetrisation is a warning on stderr.
std::function<std::unique_ptr<core::Measurement>()> MeasurementFactory(
    const SceneSpec& spec, const DenseNoise& noise, uint64_t seed,
    const std::function<void(const std::string&)>& log = {});

// core's one builder (core/source), its faults named as the command line's options: the
// symmetry check's with --symmetrize, an unknown scene with `symphoto-cli scenes`.
std::shared_ptr<const core::AcquisitionSource> BuildSource(const core::SourceSpec& source);

// Throws when the directory that would hold `path` does not exist, before any long work.
void CheckWritable(const std::string& path, const std::string& what);

// Throws a sentence naming `option` when the input file `path` does not exist, is a directory
// or cannot be read, before anything reads it.
void CheckReadable(const std::string& path, const std::string& option);

}  // namespace sp::app
