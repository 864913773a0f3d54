#pragma once

// The session the journal fuzz target resumes: a 2 x 2 ray dense measurement, its identity,
// and the patterns it asks for (shared with the seed generator, make_seeds.cpp, so that the
// seeds' journals hold these patterns' keys).

#include <cstdint>
#include <vector>

#include "core/engine/dense_measurement.h"
#include "core/io/capture_journal.h"

namespace sp::fuzz {

inline constexpr int kJournalCaptures = 3;
// The files of a session, in the order of the input's parts (a missing part: no such file).
inline const char* const kJournalFiles[] = {"session.json",      "journal.jsonl",
                                            "frames/000000.exr", "frames/000000_var.exr",
                                            "frames/000001.exr", "frames/000001_var.exr"};

inline core::DenseTransport JournalTransport() {
  core::DenseTransport t;
  t.width = 2;
  t.height = 2;
  Eigen::MatrixXf m(4, 4);
  m << 1.0f, 0.5f, 0.25f, 0.0f, 0.5f, 2.0f, 0.0f, 0.25f, 0.25f, 0.0f, 3.0f, 0.5f, 0.0f, 0.25f, 0.5f,
      4.0f;
  t.channel = {m};
  return t;
}

inline core::DenseMeasurementOptions JournalNoise() {
  core::DenseMeasurementOptions o;
  o.noise_sigma = 1e-3;
  o.seed = 7;
  o.seconds_per_capture = 0.5;
  return o;
}

inline core::JournalIdentity JournalIdentityOfFuzz() {
  core::JournalIdentity id;
  id.scene = "fuzz-dense-2x2";
  id.setup = "method=symmetric tolerance=0.05";
  id.width = 2;
  id.height = 2;
  id.channels = 1;
  id.seed = 7;
  return id;
}

// Capture k of the session: floodlit, then single blocks, then a full image pattern.
inline core::Pattern JournalPattern(int k) {
  core::Pattern p;
  if (k == 0) {
    p = core::Pattern::Blocks({core::Block{0, 0, 2, 2}});
  } else if (k == 1) {
    p = core::Pattern::Blocks({core::Block{0, 0, 1, 1}, core::Block{1, 1, 1, 1}});
  } else {
    core::Image image(4, 1);
    image << 0.25, 0.5, 0.75, 1.0;
    p = core::Pattern::Full(image);
  }
  p.sequence = k;
  return p;
}

}  // namespace sp::fuzz
