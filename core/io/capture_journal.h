#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/engine/forwarding_measurement.h"

namespace sp::core {

// What a session was started with; a resume must match it exactly.
struct JournalIdentity {
  std::string scene;    // scene name or .npy path
  std::string setup;    // method and options that decide the pattern sequence, as text
                        // (space-separated key=value tokens, compared token by token)
  int width = 0;
  int height = 0;
  int channels = 0;
  uint64_t seed = 0;
};

// Another process holds the session's lock: it is acquiring into the same directory.
class SessionInUse : public std::runtime_error {
 public:
  // `holder_pid`: the process id written in the lock file, when it could be read.
  SessionInUse(const std::string& directory, std::optional<int64_t> holder_pid);
  const std::string& directory() const { return directory_; }
  std::optional<int64_t> holder_pid() const { return holder_pid_; }

 private:
  std::string directory_;
  std::optional<int64_t> holder_pid_;
};

// The session directory refused to store a frame or its journal line for a reason that may
// pass: the disk or the quota is full (ENOSPC, EDQUOT), the directory became unwritable
// (EACCES, EPERM, EROFS) or the disk reported an error (EIO). Nothing partial is left: a frame
// file is written whole or not at all, and a journal line that was cut short is cut back to the
// last whole line. what() names the directory, the file and the error.
class StorageFault : public MeasurementError {
 public:
  StorageFault(std::string directory, std::string path, int error, const std::string& message)
      : MeasurementError(message), directory_(std::move(directory)), path_(std::move(path)), error_(error) {}
  const std::string& directory() const { return directory_; }
  const std::string& path() const { return path_; }  // the file whose write failed
  int error() const { return error_; }                // its errno

 private:
  std::string directory_;
  std::string path_;
  int error_;
};

// Where a journal's wait for its session directory stands (see JournaledMeasurement::
// WaitOnStorageFaults).
struct StorageStatus {
  bool waiting = false;   // true while a captured frame waits to be stored
  std::string directory;  // the session directory
  std::string path;       // the file whose write failed last
  int error = 0;          // its errno (ENOSPC, EDQUOT, EACCES, EPERM, EROFS, EIO)
  std::string message;    // the newest failure's sentence (StorageFault::what())
  int64_t capture = -1;   // journal index of the waiting frame (0: the first; -1: none)
  int attempts = 0;       // writes tried again for this fault
  double waited_s = 0;    // since the write failed, seconds
  int64_t recovered = 0;  // storage faults this journal recovered from so far
};

// How a journal waits when its session directory refuses a write.
struct StorageFaultOptions {
  int retry_interval_ms = 1000;  // between attempts to store the frame again, ms (1 to 3600000)
  // Longest wait for one frame, seconds; after it the capture fails with StorageFault (the
  // acquisition ends, its journal consistent). < 0: until the write succeeds or Cancel().
  double give_up_after_s = -1;
  // Told of every FaultEvent (kPaused, kStillWaiting when the reason changes or an attempt
  // fails, kResumed, kGaveUp, kCancelled), with the status after it; on the engine's thread,
  // inside Acquire.
  std::function<void(FaultEvent, const StorageStatus&)> on_status;
};

// One way in which an existing session differs from the run that would resume it.
struct IdentityDifference {
  // "format" (another format or version of the session files), "scene", "size" (WxH),
  // "channels", "seed", or a key of JournalIdentity::setup ("tolerance", ...).
  std::string field;
  std::string started;    // its value in the session; empty when the session has no such key
  std::string requested;  // its value in this run; empty when this run has no such key
};

// An existing session was started with another identity; what() lists the differences as
// key=value text, differences() says which fields they are so a caller can name its options.
class SessionMismatch : public std::runtime_error {
 public:
  SessionMismatch(const std::string& directory, std::vector<IdentityDifference> differences);
  const std::string& directory() const { return directory_; }
  const std::vector<IdentityDifference>& differences() const { return differences_; }

 private:
  std::string directory_;
  std::vector<IdentityDifference> differences_;
};

// The differences between a session's identity and a run's: scene, size, channels, seed, then
// the setup's tokens in the run's order (when a setup is not key=value tokens, the whole text,
// as field "setup"). Empty when they are the same.
std::vector<IdentityDifference> CompareIdentities(const JournalIdentity& started,
                                                  const JournalIdentity& requested);

// An exclusive lock on a session directory, held while the object lives, so that two
// processes never journal into one session. The lock is flock(2) on DIR/lock, which holds the
// holder's process id; the kernel drops it when the process ends, however it ends, so a crash
// never leaves a stale lock (the file stays, unlocked). Released before a session was written
// in the directory (no session.json: a refused run), it removes its lock file, and the
// directory if it created it, so a refusal leaves nothing.
//
//   SessionLock lock("session/");                       // throws SessionInUse if taken
//   JournaledMeasurement j(lab, std::move(lock), identity);
//
// Any thread; not shared between threads.
class SessionLock {
 public:
  // Creates the directory if needed and takes the lock without waiting. Throws SessionInUse
  // when another process (or another SessionLock of this one) holds it, std::runtime_error
  // naming the directory when it cannot be created or the lock file cannot be opened.
  explicit SessionLock(std::string directory);
  ~SessionLock();
  SessionLock(SessionLock&& other) noexcept;
  SessionLock& operator=(SessionLock&& other) noexcept;
  SessionLock(const SessionLock&) = delete;
  SessionLock& operator=(const SessionLock&) = delete;

  const std::string& directory() const { return directory_; }

 private:
  void Release();

  std::string directory_;
  int fd_ = -1;
  bool created_ = false;  // the directory did not exist before this lock
};

// A crash-safe capture journal: every capture is written to a session directory as EXR
// (value and variance) with its pattern description, and an interrupted acquisition replays the
// frames on disk instead of capturing them again. The engine is deterministic, so a resumed
// run asks for the same patterns in the same order; the journal checks each one.
//
//   JournaledMeasurement j(lab, "session/", identity);   // locks, then starts or resumes
//   AcquisitionResult r = Acquire(j, options);           // replays, then captures
//
// On disk: lock (see SessionLock), session.json (identity, format version),
// frames/NNNNNN.exr and NNNNNN_var.exr (written to a temporary file, fsynced, renamed), and
// journal.jsonl: one line per frame (index, pattern key, simulated seconds, a digest of the
// frame's pixels), appended and fsynced after the frame files are in place. A line cut short
// by a crash is ignored and that frame captured again, so nothing that was fully written is
// ever lost; a frame whose pixels no longer match their digest is captured again. Frames are stored as
// float32 and every capture, live or replayed, is returned as stored, so a resumed run equals
// an uninterrupted one exactly.
//
// A full disk or an unwritable directory (StorageFault) either ends the capture (the default:
// Acquire throws StorageFault) or, after WaitOnStorageFaults, pauses it like a lost device
// pauses FaultTolerantMeasurement: Acquire keeps the captured frame in memory, reports the
// fault, tries to store it again every retry interval and returns it once it is on disk; Cancel
// ends the wait with AcquisitionCancelled. Either way the journal holds whole frames only.
//
// The test hook SP_TEST_WRITE_FAULT (core/io/atomic_file.h) fails its frame writes and journal
// appends on demand; a failed append has written half of its line first, as a full disk can.
//
// Acquire and the rest are used from the engine's thread; Cancel and storage_status from any.
class JournaledMeasurement : public ForwardingMeasurement {
 public:
  // Locks the session directory (SessionLock), then opens (or creates) the session. Throws
  // SessionInUse when another process holds the session, SessionMismatch when it was started
  // with another identity, std::runtime_error naming the directory when it cannot be created.
  JournaledMeasurement(Measurement& inner, std::string session_dir, JournalIdentity identity);
  // The same with a lock the caller took earlier (before opening devices, say).
  JournaledMeasurement(Measurement& inner, SessionLock lock, JournalIdentity identity);
  ~JournaledMeasurement() override;
  JournaledMeasurement(const JournaledMeasurement&) = delete;
  JournaledMeasurement& operator=(const JournaledMeasurement&) = delete;

  // Throws std::runtime_error if the pattern differs from the journal's at this position
  // ("the acquisition diverges from the session"); MeasurementError from the device.
  Capture Acquire(const Pattern& pattern) override;

  // The inner measurement's capture clock: simulated seconds of its pattern captures so far,
  // without the one-time setup its first capture also carries (a virtual lab's black-level
  // frames). A resumed session's first live capture is the inner measurement's first, so it
  // carries that setup a second time (the run that took frame 1 counted it already); with a
  // clock, that capture is recorded and returned with its own time instead, and a resumed
  // session's capture times equal an uninterrupted run's. Without one, times are as reported.
  // Call before the first Acquire.
  void set_capture_clock(std::function<double()> seconds) { capture_clock_ = std::move(seconds); }

  // From now on a StorageFault pauses Acquire instead of ending it (see the class comment).
  // Throws std::invalid_argument naming a bad option. Call before the first Acquire.
  void WaitOnStorageFaults(StorageFaultOptions options);
  // Ends a wait for the session directory (now or later) with AcquisitionCancelled; the frame
  // that waited is not journaled (its files, if any were written, are removed). Any thread.
  void Cancel();
  StorageStatus storage_status() const;

  int64_t frames_on_disk() const { return int64_t(keys_.size()); }
  // The first frame on disk that could not be replayed (damaged, not finite, another size) and
  // was captured again with those after it, and why; -1 and "" when none was.
  int64_t recaptured_from() const { return recaptured_from_; }
  const std::string& damaged_frame() const { return damaged_; }
  int64_t replayed() const { return replayed_; }
  int64_t captured() const { return captured_; }
  const std::string& directory() const { return dir_; }

  // A short text that identifies a pattern (its lit blocks, or a hash of its image).
  static std::string PatternKey(const Pattern& pattern);

 private:
  std::string FramePath(int64_t index, bool variance) const;
  // Stores frame k (both files, then its journal line), waiting out storage faults when told to.
  void Store(int64_t k, const std::string& key, const Capture& capture);
  // One attempt at it; throws StorageFault when the directory refuses, runtime_error otherwise.
  void TryStore(int64_t k, const std::string& key, const Capture& capture);
  // Appends `line` after the last whole line (cutting back what a failed attempt left).
  void AppendLine(const std::string& line);
  void Report(FaultEvent event);

  SessionLock lock_;
  std::string dir_;
  JournalIdentity identity_;
  std::function<double()> capture_clock_;
  std::vector<std::string> keys_;      // pattern key of each frame on disk
  std::vector<double> seconds_;        // simulated capture time of each frame
  std::vector<std::string> digests_;   // FrameDigest of each frame ("" in older journals)
  // Saturated values of each frame (Capture::saturated), as indices ray * channels + channel.
  std::vector<std::vector<int64_t>> saturated_;
  std::vector<int64_t> line_ends_;     // byte offset of the end of each frame's journal line
  int64_t recaptured_from_ = -1;
  std::string damaged_;
  int64_t next_ = 0;
  int64_t replayed_ = 0;
  int64_t captured_ = 0;
  int journal_fd_ = -1;

  // The storage wait (WaitOnStorageFaults, Cancel); status_ and cancelled_ under mutex_.
  bool wait_on_storage_ = false;
  StorageFaultOptions storage_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool cancelled_ = false;
  StorageStatus status_;
  std::chrono::steady_clock::time_point since_;
};

}  // namespace sp::core
