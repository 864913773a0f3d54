#pragma once

#include <QString>
#include <QWidget>
#include <memory>

#include "core/run/run_controller.h"

QT_BEGIN_NAMESPACE
class QLabel;
class QProgressBar;
QT_END_NAMESPACE

namespace sp::ui {

// How a run stands, as the acquisition panel shows it under its buttons: a progress bar (level,
// pattern i of the level's count, ETA of the level; then the validation captures), a line of
// times and counts, the session the run is journaled in, a device or storage fault the run
// waits on, and, after the run, its summary and the self-validation's estimate.
//
//   RunStatusView status;
//   status.begin(tr("groove-textured 64x64 · symmetric"));
//   status.showProgress(progress, paused);
//   const QString line = status.showFinished(*outcome, counts);
//
// GUI thread only.
class RunStatusView : public QWidget {
  Q_OBJECT

 public:
  explicit RunStatusView(QWidget* parent = nullptr);

  void begin(const QString& description);
  // `holding`: paused, or waiting for a device (the times line then keeps its pause text).
  void showProgress(const core::RunProgress& p, bool holding);
  void showPaused(bool paused);
  // The finished run's summary and validation; returns the line for the status bar.
  QString showFinished(const core::RunOutcome& outcome, const QString& counts);
  // A device fault of a run on a rig: what happened, and that the run waits for the device
  // (retrying every `options.retry_interval_ms`). Returns the line for the status bar ("" when
  // there is nothing new to say).
  QString showDeviceFault(core::FaultEvent event, const core::FaultStatus& status,
                          const core::FaultToleranceOptions& options);
  // The session directory refused a frame, stored it after all, or the wait ended. Returns the
  // line for the status bar.
  QString showStorageFault(core::FaultEvent event, const core::StorageStatus& status);
  // Where the run is journaled (or why it is not), under the progress; empty hides it.
  void setSessionText(const QString& text);
  QString sessionText() const;
  // A sentence in the summary's place (a refused start, a bad option).
  void setSummary(const QString& text);

  // While a capture waits for a device: the fault as shown; else empty.
  QString faultText() const;
  // The last run's validation line as shown (empty when it had none).
  QString validationText() const;

 private:
  // The fault is over: hides it and shows `text` (when not empty) in its place; returns `text`.
  QString endFault(const QString& text);

  QProgressBar* progress_ = nullptr;
  QLabel* progress_label_ = nullptr;
  QLabel* session_label_ = nullptr;
  QLabel* fault_label_ = nullptr;  // shown while a capture waits for a device or the disk
  QLabel* summary_label_ = nullptr;
  QLabel* validation_label_ = nullptr;
};

}  // namespace sp::ui
