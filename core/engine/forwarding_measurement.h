#pragma once

#include "core/engine/measurement.h"

namespace sp::core {

// A measurement that passes everything to another one; decorators (journal, pacing) derive
// from it and override what they change. The inner measurement must outlive it.
class ForwardingMeasurement : public Measurement {
 public:
  explicit ForwardingMeasurement(Measurement& inner) : inner_(inner) {}
  int width() const override { return inner_.width(); }
  int height() const override { return inner_.height(); }
  int channels() const override { return inner_.channels(); }
  Capture Acquire(const Pattern& pattern) override { return inner_.Acquire(pattern); }
  int64_t exposures_taken() const override { return inner_.exposures_taken(); }
  int64_t exposures_skipped() const override { return inner_.exposures_skipped(); }
  bool wants_prediction() const override { return inner_.wants_prediction(); }
  bool has_ground_truth() const override { return inner_.has_ground_truth(); }
  Image Exact(const Image& pattern) const override { return inner_.Exact(pattern); }

 protected:
  Measurement& inner() { return inner_; }

 private:
  Measurement& inner_;
};

// Sleeps after every capture for its simulated time times `factor`, so that a simulated rig
// runs at (a fraction of) the pace of a real one: for demonstrations and for interrupting an
// acquisition at a chosen point in tests.
class PacedMeasurement : public ForwardingMeasurement {
 public:
  PacedMeasurement(Measurement& inner, double factor);
  Capture Acquire(const Pattern& pattern) override;

 private:
  double factor_;
};

}  // namespace sp::core
