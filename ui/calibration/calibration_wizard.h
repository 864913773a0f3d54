#pragma once

#include <QString>
#include <QStringList>
#include <QWizard>
#include <QWizardPage>
#include <array>
#include <memory>

#include "core/calib/calibration_session.h"
#include "core/calib/mirror_rig.h"
#include "ui/common/job_worker.h"
#include "ui/devices/device_choice.h"

QT_BEGIN_NAMESPACE
class QLabel;
class QLineEdit;
class QPushButton;
class QTableWidget;
class QChartView;
QT_END_NAMESPACE

namespace sp::ui {

class ImageView;
class CalibrationWizard;

// One step of the calibration: what it does, the camera's preview of it, its verdict and its
// figures, and Run / Redo. The page is complete when the step has passed. GUI thread only.
class CalibrationStepPage : public QWizardPage {
  Q_OBJECT

 public:
  CalibrationStepPage(CalibrationWizard* wizard, core::CalibrationStep step, const QString& what);
  bool isComplete() const override;
  core::CalibrationStep step() const { return step_; }
  // Shows the step's result (or its absence) from the session.
  void refresh();
  void setBusy(bool busy);
  QLabel* verdict() const { return verdict_; }
  ImageView* preview() const { return preview_; }
  QPushButton* runButton() const { return run_; }
  QTableWidget* outlines() const { return outlines_; }
  QChartView* noiseChart() const { return noise_chart_; }

 private:
  void fillOutlines();
  void fillNoiseChart();
  void outlineEdited(int row, int column);

  CalibrationWizard* wizard_;
  core::CalibrationStep step_;
  ImageView* preview_ = nullptr;
  QLabel* verdict_ = nullptr;
  QPushButton* run_ = nullptr;
  QTableWidget* outlines_ = nullptr;  // segmentation only: the views' corners, editable
  QChartView* noise_chart_ = nullptr;  // noise only: the photon transfer curve
  bool filling_ = false;
};

// The last page: where the calibration file goes, and writing it.
class CalibrationSavePage : public QWizardPage {
  Q_OBJECT

 public:
  explicit CalibrationSavePage(CalibrationWizard* wizard);
  bool isComplete() const override;
  void initializePage() override;
  QLineEdit* path() const { return path_; }
  QPushButton* writeButton() const { return write_; }
  QLabel* status() const { return status_; }

 private:
  CalibrationWizard* wizard_;
  QLineEdit* path_ = nullptr;
  QPushButton* write_ = nullptr;
  QLabel* status_ = nullptr;
  bool written_ = false;
};

// The calibration wizard: one page per step (exposure and black level, coaxial alignment, Gray
// code, segmentation of the views, the ray space, the symmetry check, the projector response),
// then the calibration file. Each step runs on a worker thread when its page's Run is pressed
// (or runStep is called); Next is enabled once it has passed; Redo reruns it (and discards what
// depends on it). On the virtual lab it calibrates the mirror-array rig on its target.
//
//   auto* w = CalibrationWizard::ForVirtualLab(48, parent);   // 48 x 48 rays, 3 x 3 views
//   w->show();
//
// GUI thread only.
class CalibrationWizard : public QWizard {
  Q_OBJECT

 public:
  // Takes the rig (which must outlive nothing else: the wizard owns it) and the options.
  CalibrationWizard(std::shared_ptr<core::RawRig> rig, core::CalibrationOptions options,
                    QWidget* parent = nullptr);
  ~CalibrationWizard() override;
  // The virtual lab's mirror-array rig with its white target, for a ray space of rays x rays.
  static CalibrationWizard* ForVirtualLab(int rays, QWidget* parent = nullptr);
  // The devices of `choice` (a camera and the projector's screen, or the hardware layer's
  // virtual camera), seen raw. With `prompt_projector_off` the exposure step asks the user, in
  // a message box, to switch the projector off for the dark image and on again; without, its
  // black level is not measured. Throws std::runtime_error with a sentence when the devices
  // cannot be opened (OpenRawRigFor).
  static CalibrationWizard* ForDevices(const DeviceChoice& choice, core::CalibrationOptions options,
                                       bool prompt_projector_off, QWidget* parent = nullptr);
  // Prompts answered so far (ForDevices with prompt_projector_off).
  int projectorPrompts() const { return *prompts_; }

  // Runs a step on the worker thread; stepFinished follows. Ignored while a step runs.
  void runStep(core::CalibrationStep step);
  // Runs a step on the calling (GUI) thread and shows its result; for the screenshot tour.
  void runStepHere(core::CalibrationStep step);
  bool busy() const { return busy_; }
  const core::CalibrationSession& session() const { return *session_; }
  core::CalibrationSession& session() { return *session_; }
  CalibrationStepPage* stepPage(core::CalibrationStep step) const { return pages_[size_t(step)]; }
  CalibrationSavePage* savePage() const { return save_; }
  // Writes the calibration (throws core::CalibrationError or std::exception with a sentence).
  void writeCalibration(const QString& path);
  QString lastWritten() const { return last_written_; }

 signals:
  void stepFinished(int step, bool passed, const QString& summary);
  void calibrationWritten(const QString& path);

 private:
  void finished(core::CalibrationStep step, const QString& error);

  std::shared_ptr<core::RawRig> rig_;
  std::shared_ptr<int> prompts_ = std::make_shared<int>(0);
  std::unique_ptr<core::CalibrationSession> session_;
  std::array<CalibrationStepPage*, core::kCalibrationSteps> pages_{};
  CalibrationSavePage* save_ = nullptr;
  bool busy_ = false;
  QString last_written_;
  JobWorker worker_;  // last member: destroyed (and joined) first
};

// Opens a calibration wizard (non-modal, deleted when closed): on the virtual lab's mirror array
// when `choice` is the virtual lab; otherwise, after a dialog asking for the views (3 x 3 mirror
// array or a plain coaxial rig), the ray space and whether to prompt for the projector's lamp,
// on the chosen devices. A device that cannot be opened is said in a message box. Returns the
// wizard, or null when the dialog was cancelled or the devices could not be opened.
CalibrationWizard* OpenCalibrationWizard(QWidget* parent, const DeviceChoice& choice);

// Runs the wizard on the virtual lab from start to finish (each step synchronously) and writes
// one PNG per page into `dir`: calibration-1-exposure.png ... calibration-8-save.png. Returns
// the paths; on failure, the paths so far and a sentence in *error.
QStringList WriteCalibrationScreenshots(const QString& dir, QString* error);

}  // namespace sp::ui
