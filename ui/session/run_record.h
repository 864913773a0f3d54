#pragma once

#include <QByteArray>
#include <QDateTime>
#include <QString>
#include <QStringList>
#include <cstdint>
#include <vector>

#include "core/io/capture_journal.h"
#include "ui/devices/device_choice.h"
#include "ui/session/session_settings.h"

namespace sp::ui {

// A GUI acquisition's session: every capture is journaled (core::JournaledMeasurement) into a
// directory of its own under the user's data directory, beside run.json, this record of what
// started it. A run the GUI did not end (a crash, a kill, a power cut, the window closed while it
// ran, a failure) leaves its session behind; the next start offers to resume it, which replays
// the frames on disk and captures the rest, to the tensor an uninterrupted run gives. A run that
// finished, or that the user cancelled, has its session removed: its frames are not needed.
//
//   const QString dir = NewSessionDirectory(SessionsDirectory());
//   WriteRunRecordFile(dir, record);
//   journaling.identity = RunIdentity(record, width, height, channels);
//   ...
//   for (const InterruptedRun& r : FindInterruptedRuns(SessionsDirectory())) ...
struct RunRecord {
  // The acquisition form (the source with its calibration, the method and its options).
  AcquisitionSettings settings;
  DeviceChoice devices;  // the virtual lab, or the camera and projector of a rig
  QString label;         // "groove-textured 64x64 · symmetric", for the offer to resume
  QDateTime started;     // UTC
};

// The record as JSON ("format": "symphoto-gui-run", version 1) and back. Reading throws
// std::runtime_error with a sentence naming `name` (its path) and the fault: not JSON, not an
// object, another format, or a field of the wrong type. Any thread.
QByteArray WriteRunRecord(const RunRecord& record);
RunRecord ReadRunRecord(const QByteArray& json, const QString& name);

// Writes DIR/run.json atomically, creating DIR. Throws std::runtime_error naming the file.
void WriteRunRecordFile(const QString& dir, const RunRecord& record);

// What a run's session is journaled with: the source (a built-in scene, a .npy file or the
// rig's camera and screen, and the calibration), the measured size and channels, the seed, and
// the options that decide the sequence of patterns, as key=value tokens. A resume with another
// identity is refused (core::SessionMismatch).
core::JournalIdentity RunIdentity(const RunRecord& record, int width, int height, int channels);

// The directory that holds the GUI's sessions: "sessions" in the application's data directory
// (QStandardPaths::AppDataLocation: ~/.local/share/symphoto/symphoto/sessions on Linux, under
// $XDG_DATA_HOME when it is set).
QString SessionsDirectory();
// A new, not yet existing directory under `root`, named after the time (UTC): 20261224-183005-123.
QString NewSessionDirectory(const QString& root);

// A session under the sessions directory that a run left behind and no process is acquiring into.
struct InterruptedRun {
  QString directory;
  RunRecord record;
  int64_t frames = 0;  // whole frames in its journal
};

// The interrupted runs under `root`, newest first: directories with a readable run.json and at
// least one journaled frame whose lock no process holds. A directory whose record cannot be read
// is skipped, and why is appended to `problems` (when given). Any thread.
std::vector<InterruptedRun> FindInterruptedRuns(const QString& root, QStringList* problems = nullptr);

// Removes a session directory (its frames, journal, record and lock). Returns false, with the
// reason in `error`, when it cannot.
bool RemoveSession(const QString& directory, QString* error = nullptr);

}  // namespace sp::ui
