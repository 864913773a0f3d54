#pragma once

#include <QByteArray>
#include <QJsonObject>
#include <QString>
#include <cstdint>
#include <functional>
#include <string>

#include "core/baselines/lanczos.h"
#include "core/engine/rank1_test.h"
#include "core/eval/method_runner.h"
#include "core/eval/self_validation.h"
#include "ui/session/acquisition_source.h"

class QSettings;

namespace sp::ui {

// The acquisition form's last session as kept in QSettings (keys "session/..."; the source as
// one JSON text, session/source, in the codec of the sidecar and the run record): decoded and
// encoded here, Qt Core only, so that the decoding can be tested without widgets. Settings
// written before session/source (a key per field) are still read.
//
//   AcquisitionSettings s = ReadAcquisitionSettings(settings);  // defaults for what is missing
//   panel.apply(s);  ...  WriteAcquisitionSettings(s, settings);
struct AcquisitionSettings {
  SourceSpec source;  // what to measure (its calibration is not kept)
  core::Method method = core::Method::kSymmetric;
  double tolerance = core::Rank1TestOptions{}.tolerance;  // rank-1 test tolerance (fraction)
  bool rms_test = false;     // the RMS rank-1 test instead of the noise-aware one
  double rms_threshold = 0;  // the RMS test's threshold, units of T
  int max_levels = -1;       // deepest level measured; -1: no limit
  int budget = int(core::LanczosOptions{}.pattern_budget);       // baselines' captures
  int validation_captures = core::ValidationOptions{}.captures;  // K self-validation patterns
  double pace = 0;  // capture pacing of the virtual lab, seconds (0: none)
};

// Reads the settings written by WriteAcquisitionSettings. A missing key, a value of another
// type, an unknown method and a number that is not finite each give that field's default;
// nothing is refused (the form's spin boxes clamp the ranges). Any thread, on a QSettings no
// other thread uses.
AcquisitionSettings ReadAcquisitionSettings(const QSettings& settings);
void WriteAcquisitionSettings(const AcquisitionSettings& s, QSettings& settings);

// A source as JSON fields of `o`, as the tensor sidecar and a GUI run's record
// (ui/session/run_record.h) keep it: core's codec (core/source/source_spec_json.h) over Qt's JSON
// objects. Reading calls `fail` (which throws) with the fault when a field has the wrong type.
SourceSpec ReadSourceJson(const QJsonObject& o, const std::function<void(const QString&)>& fail);
// `json` as an object; calls `fail` (which throws) when it is not JSON ("is not JSON (garbage at
// the end of the document at byte 7)") or not an object.
QJsonObject ReadJsonObject(const QByteArray& json, const std::function<void(const QString&)>& fail);
void WriteSourceJson(const SourceSpec& spec, QJsonObject& o);

// What the session sidecar beside a tensor file (TENSOR.session.json) says about the tensor.
struct TensorSidecar {
  SourceSpec spec;     // the scene or .npy it was measured from
  std::string method;  // "symmetric", "dual", ... or empty
};

// Decodes a sidecar (`name`: its path, for messages). Throws std::runtime_error with a sentence
// naming it and the fault when it is not JSON, not an object, not a symphoto session ("format"
// is not "symphoto-session"), has a "method" that is not a text or a source field of the wrong
// type (ReadSourceJson). MainWindow reads sidecars with it. Any thread.
TensorSidecar ReadTensorSidecar(const QByteArray& json, const QString& name);
QByteArray WriteTensorSidecar(const TensorSidecar& sidecar);

}  // namespace sp::ui
