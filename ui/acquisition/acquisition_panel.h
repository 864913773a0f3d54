#pragma once

#include <QWidget>
#include <memory>

#include "ui/acquisition/acquisition_session.h"
#include "ui/acquisition/method_form.h"
#include "ui/acquisition/setup_checklist.h"
#include "ui/acquisition/source_form.h"
#include "ui/common/job_worker.h"
#include "ui/common/metatypes.h"
#include "ui/devices/device_choice.h"
#include "ui/devices/rig_measurement.h"
#include "ui/session/acquisition_source.h"
#include "ui/session/run_record.h"

QT_BEGIN_NAMESPACE
class QPushButton;
class QSettings;
class QTimer;
QT_END_NAMESPACE

namespace sp::ui {

class LevelsView;
class RunStatusView;
class SetupChecklistDialog;

// The acquisition panel: what to measure (a built-in virtual-lab scene or a .npy transport, its
// size and channels, the noise seed), how (method, rank-1 test and tolerance, level limit,
// Lanczos budget, validation captures, rig pace), and the run's controls (start, pause/resume,
// cancel) with a progress bar (level, pattern i of the level's count, ETA of the level; then the
// validation captures) and, after a run, its summary and the self-validation's estimate (with
// its interval, noise floor and, on the virtual lab, the true error). Its LevelsView (placed by the
// main window) holds the per-level table and the error-against-time chart, filled live. The
// scene is built on a worker thread whenever the form changes; start waits for it. With devices
// other than the virtual lab's chosen (setDevices), start runs a hw::Rig over them instead; a
// device fault there pauses the run, the panel says which device failed, what happened and
// that the run waits for it to come back, and the run continues by itself once it is back
// (Resume tries again at once, Cancel ends the wait).
//
// A capture on devices starts only from a passed set-up checklist (setup_checklist.h) for the
// devices, size and exposure now chosen, or from startAnyway(): start() without one shows the
// checklist (Run, Start anyway, Cancel) instead. A resumed run (resumeRun) needs none: it goes
// on with the devices of a run that started before.
//
// Every run is journaled (see ui/session/run_record.h): its captures go to a session directory
// under sessionsRoot() as they are taken, which the panel names under the progress. A run that
// finishes or that the user cancels has its session removed; one that fails keeps it, and so
// does a run the process did not live to end. resumeRun() continues such a run: the form takes
// the run's settings and devices, and the start replays the frames on disk.
//
//   AcquisitionPanel p;
//   p.setSourceSpec({.scene = "groove-textured", .width = 16, .height = 16});
//   p.start();                     // -> runFinished(outcome)
//
// GUI thread only.
class AcquisitionPanel : public QWidget {
  Q_OBJECT

 public:
  explicit AcquisitionPanel(QWidget* parent = nullptr);
  ~AcquisitionPanel() override;

  SourceSpec sourceSpec() const;
  void setSourceSpec(const SourceSpec& spec);
  core::RunOptions runOptions() const;
  void setMethod(core::Method method);
  void setTolerance(double tolerance);
  void setPace(double pace);
  // Levels below level 0 to acquire (-1: until resolved).
  void setMaxLevels(int levels);
  // Validation patterns captured after a run (0: none).
  void setValidationCaptures(int captures);
  // The devices to acquire with: the virtual lab (the scene of the form; lightfield-3x3 through
  // the mirror-array rig and the devices' calibration when there is one), or a hw::Rig over the
  // chosen camera and projector screen, at the form's size or in the calibration's ray space.
  void setDevices(const DeviceChoice& devices);
  const DeviceChoice& devices() const { return devices_; }
  // How start opens the devices (default: OpenRigForAcquisition), e.g. devices of a test; the
  // checklist's symmetry and capture-time items open them the same way.
  void setRigOpener(RigOpener opener);
  // The HDR bracket's base exposure of a capture on devices, us (0: the rig's default), as the
  // checklist checks it: the devices' DeviceChoice::exposure_us (setDevices), set here alone.
  void setExposure(double exposure_us);
  double exposure() const { return devices_.exposure_us; }
  // What the checklist checks now: the devices, the form's size and method, the exposure.
  SetupChecklistOptions checklistOptions() const;
  // The checklist's items as last checked (for the devices, size and exposure now chosen; all
  // "not checked" after a change of any).
  const ChecklistResult& checklistResult() const;
  // True when every item passed for the devices, size and exposure now chosen.
  bool checklistPassed() const;
  bool checklistRunning() const;
  SetupChecklistDialog* checklistDialog() const { return checklist_dialog_; }
  // While a capture waits for a device that failed: what happened and that the run waits for
  // it (as the panel shows it); else empty.
  QString faultMessage() const;
  // The last run's validation line as the panel shows it (empty when it had none).
  QString validationText() const;
  // The scene ready to measure (null while it builds or when it failed).
  std::shared_ptr<const AcquisitionSource> source() const { return source_; }
  AcquisitionSession* session() const { return session_; }
  LevelsView* levels() const { return levels_; }
  bool running() const { return session_->running(); }
  void loadSettings(QSettings& settings);
  void saveSettings(QSettings& settings) const;
  // The form as settings (the source with its calibration, the method and its options), and back.
  AcquisitionSettings settings() const;
  void applySettings(const AcquisitionSettings& settings);
  // Where the runs' sessions go (default: SessionsDirectory()).
  QString sessionsRoot() const { return sessions_root_; }
  void setSessionsRoot(const QString& root) { sessions_root_ = root; }
  // The session directory of the current (or last) run; empty when it was not journaled.
  QString sessionDirectory() const { return session_dir_; }
  // What the panel says of the run's session (where it is journaled, what was replayed).
  QString sessionText() const;

 public slots:
  void start();
  void togglePause();
  void cancel();
  // Shows the set-up checklist (devices only).
  void showChecklist();
  // Checks every item of the checklist, or one on its own (a CheckItem), on the devices; the
  // result arrives with checklistFinished. Not while a run holds the devices.
  void runChecklist();
  void runChecklistItem(int item);
  // Starts the capture on devices without a passed checklist (the user's explicit choice).
  void startAnyway();
  // Continues an interrupted run (FindInterruptedRuns): takes its settings and devices and
  // starts, replaying the frames of its session. The devices of a rig are opened as by start.
  void resumeRun(const sp::ui::InterruptedRun& run);
  // Builds the scene of the form now (instead of after the typing pause).
  void rebuildSource();

 signals:
  void sourceReady(std::shared_ptr<const sp::ui::AcquisitionSource> source);
  void sourceFailed(const QString& message);
  void runStarted();
  // The run ended (complete, cancelled or failed); the tensor is in outcome->run.result.
  void runFinished(std::shared_ptr<const sp::core::RunOutcome> outcome);
  void statusMessage(const QString& message);
  // The user asked to open a saved session (a tensor file and its sidecar).
  void openSessionRequested();
  // The checklist ended; `passed`: every item passed.
  void checklistFinished(bool passed);

 private:
  void buildUi();
  void formChanged();
  void updateEnabled();
  void onStarted(const QString& description);
  void onLevel(const core::LevelStats& stats);
  void onProgress(const core::RunProgress& p);
  void onFinished(std::shared_ptr<const core::RunOutcome> outcome);
  void onDeviceFault(core::FaultEvent event, const core::FaultStatus& status);
  void onStorageFault(core::FaultEvent event, const core::StorageStatus& status);
  // The journal of a run about to start on `width` x `height` rays of `channels`: a new session
  // (its record written) or the one resumeRun chose. Empty, and said so, when the session
  // directory cannot be written: the run then goes unjournaled.
  std::optional<core::SessionJournaling> journalFor(int width, int height, int channels,
                                                    const QString& label);
  // After the start: shows the session, or removes a new one the run did not start in.
  void journalStarted(const std::optional<core::SessionJournaling>& journal, bool started);
  // After the run: a finished or cancelled run's session is removed, a failed one kept.
  void settleJournal(const core::RunOutcome& outcome);
  void startOnRig(const core::RunOptions& options);
  // The checklist shown anew, its result forgotten when the devices, size or exposure changed.
  void refreshChecklist();
  void runChecklistItems(const std::vector<CheckItem>& items);
  // The source's description, and whether the devices' calibration applies to it.
  QString sourceText() const;
  // Under the form: the scene's description on the virtual lab, what the devices measure else.
  void showSourceStatus();

  std::shared_ptr<const AcquisitionSource> source_;
  bool building_ = false;
  bool start_when_ready_ = false;
  double run_time_s_ = 0;  // cumulative rig time of the current run's levels
  bool loading_settings_ = false;
  DeviceChoice devices_;
  RigOpener rig_opener_;
  core::FaultToleranceOptions fault_options_;  // the GUI waits for a device until it is back
  QString sessions_root_;      // where new sessions go
  QString session_dir_;        // the current (or last) run's session
  bool session_new_ = false;   // session_dir_ was created for the current run
  QString resume_dir_;         // the next start resumes this session (resumeRun)
  bool cancel_requested_ = false;  // the user cancelled the current run
  bool start_anyway_ = false;      // the start under way skips the checklist (startAnyway)
  SetupChecklistRunner* checklist_ = nullptr;
  SetupChecklistDialog* checklist_dialog_ = nullptr;

  SourceForm* source_form_ = nullptr;  // what to measure
  MethodForm* method_form_ = nullptr;  // how
  QPushButton* start_button_ = nullptr;
  QPushButton* pause_button_ = nullptr;
  QPushButton* cancel_button_ = nullptr;
  RunStatusView* status_ = nullptr;  // progress, session, faults, summary, validation
  QTimer* rebuild_timer_ = nullptr;

  AcquisitionSession* session_ = nullptr;
  LevelsView* levels_ = nullptr;  // our child until the main window docks it
  JobWorker builder_;             // last: joined first
};

}  // namespace sp::ui
