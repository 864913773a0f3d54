#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/engine/forwarding_measurement.h"

namespace sp::core {

// What a session was started with; a resume must match it exactly.
struct JournalIdentity {
  std::string scene;    // scene name or .npy path
  std::string setup;    // method and options that decide the pattern sequence, as text
  int width = 0;
  int height = 0;
  int channels = 0;
  uint64_t seed = 0;
};

// A crash-safe capture journal: every capture is written to a session directory as EXR
// (value and variance) with its pattern description, and an interrupted acquisition replays the
// frames on disk instead of capturing them again. The engine is deterministic, so a resumed
// run asks for the same patterns in the same order; the journal checks each one.
//
//   JournaledMeasurement j(lab, "session/", identity);   // starts or resumes
//   AcquisitionResult r = Acquire(j, options);           // replays, then captures
//
// On disk: session.json (identity, format version), frames/NNNNNN.exr and NNNNNN_var.exr
// (written to a temporary file, fsynced, renamed), and journal.jsonl: one line per frame
// (index, pattern key, simulated seconds), appended and fsynced after the frame files are in
// place. A line cut short by a crash is ignored and that frame captured again, so nothing
// that was fully written is ever lost. Frames are stored as float32 and every capture, live
// or replayed, is returned as stored, so a resumed run equals an uninterrupted one exactly.
// Not thread-safe; used from the engine's thread.
class JournaledMeasurement : public ForwardingMeasurement {
 public:
  // Opens (or creates) the session. Throws std::runtime_error naming the directory when it
  // cannot be created, or when an existing session was started with another identity.
  JournaledMeasurement(Measurement& inner, std::string session_dir, JournalIdentity identity);
  ~JournaledMeasurement() override;
  JournaledMeasurement(const JournaledMeasurement&) = delete;
  JournaledMeasurement& operator=(const JournaledMeasurement&) = delete;

  // Throws std::runtime_error if the pattern differs from the journal's at this position
  // ("the acquisition diverges from the session"); MeasurementError from the device.
  Capture Acquire(const Pattern& pattern) override;

  int64_t frames_on_disk() const { return int64_t(keys_.size()); }
  int64_t replayed() const { return replayed_; }
  int64_t captured() const { return captured_; }
  const std::string& directory() const { return dir_; }

  // A short text that identifies a pattern (its lit blocks, or a hash of its image).
  static std::string PatternKey(const Pattern& pattern);

 private:
  std::string FramePath(int64_t index, bool variance) const;

  std::string dir_;
  JournalIdentity identity_;
  std::vector<std::string> keys_;      // pattern key of each frame on disk
  std::vector<double> seconds_;        // simulated capture time of each frame
  int64_t next_ = 0;
  int64_t replayed_ = 0;
  int64_t captured_ = 0;
  int journal_fd_ = -1;
};

}  // namespace sp::core
