#pragma once

#include <functional>
#include <memory>
#include <vector>
#include <string>

#include "core/engine/dense_measurement.h"

namespace sp::app {

// Where a scene comes from on the command line: a .npy file (with its ray image size) or the
// name of a built-in scene (with the size to build it at).
struct SceneSpec {
  std::string scene;       // FILE.npy or a built-in name
  int width = 0;           // --width, or from --size
  int height = 0;          // --height, or from --size
  std::string size;        // --size WxH
};

// Parses "WxH" into width and height; throws a sentence naming the value when malformed.
void ParseSize(const std::string& text, int* width, int* height);

// Loads a .npy transport or builds a built-in dense scene. Throws with a clear message.
core::DenseTransport LoadScene(const SceneSpec& spec);

// Names of the built-in scenes, in catalogue order.
std::vector<std::string> BuiltInSceneNames();

// A factory of fresh measurements of a scene (each call: same seed, same noise), for running
// several methods on one scene. Dense transports get Gaussian noise of `noise_relative` times
// the brightest floodlit pixel.
std::function<std::unique_ptr<core::Measurement>()> MeasurementFactory(const SceneSpec& spec,
                                                                        double noise_relative,
                                                                        uint64_t seed);

// Refuses a transport that is not symmetric within `tolerance` (relative to max |T|), naming
// the worst entry, unless `symmetrize`, which replaces T by (T + T^T) / 2 and says so.
void EnsureSymmetric(core::DenseTransport& t, const std::string& name, double tolerance,
                     bool symmetrize);

// Throws when the directory that would hold `path` does not exist, before any long work.
void CheckWritable(const std::string& path, const std::string& what);

}  // namespace sp::app
