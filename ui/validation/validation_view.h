#pragma once

#include <QWidget>
#include <memory>
#include <vector>

#include "core/run/run_controller.h"
#include "ui/common/job_worker.h"
#include "ui/common/metatypes.h"
#include "ui/devices/device_choice.h"
#include "ui/session/acquisition_source.h"
#include "ui/validation/validation_result.h"

QT_BEGIN_NAMESPACE
class QComboBox;
class QLabel;
class QPushButton;
class QTableWidget;
QT_END_NAMESPACE

namespace sp::ui {

class ImageView;
class RunValidationPanel;

// The validation view (the paper's Fig. 1 b against c): one pattern through the virtual lab —
// its exact ground truth and a noisy capture — or, with hardware devices chosen (setDevices),
// through a hw::Rig over them, beside the tensor's relit prediction, with the difference image
// and the RMS error. The pattern is the one painted in the relighting view or a test pattern.
// Computation runs on a worker thread with its own virtual lab or rig (never the measurement an
// acquisition uses; do not validate on a rig while it acquires); the newest request wins.
//
// The pattern choice kRunCaptures shows instead the last run's own validation captures
// (setRunValidation; RunOutcome::validation_samples), taking no new capture: the report's
// estimate per class of light (with its interval, noise floor and true error where known), the
// list of captures with each one's error, and for the chosen one its pattern, the capture, the
// prediction and their difference.
//
//   ValidationView v;
//   v.setSource(source); v.setTensor(tensor, layout);
//   v.validate();                       // -> validated(relative_rms)
//   v.setRunValidation(outcome);        // lists the run's captures, shows the first
//
// GUI thread only.
class ValidationView : public QWidget {
  Q_OBJECT

 public:
  enum PatternChoice { kPainted, kFloodlit, kBar, kBlocks, kRandom, kRunCaptures };

  explicit ValidationView(QWidget* parent = nullptr);
  ~ValidationView() override;

  void setSource(std::shared_ptr<const AcquisitionSource> source);
  // The devices to validate with: the virtual lab (the source) or a rig over the chosen ones.
  void setDevices(const DeviceChoice& devices) { devices_ = devices; }
  // True while an acquisition uses the devices: validating on a rig is refused meanwhile.
  void setDevicesInUse(bool in_use) { devices_in_use_ = in_use; }
  void setTensor(std::shared_ptr<const core::HierarchicalTensor> tensor, const ViewLayout& layout);
  void setPaintedPattern(std::shared_ptr<const core::Image> pattern);
  void setPatternChoice(PatternChoice choice);
  void setViewTile(int tile);
  // The last run's validation (its report and captures). With captures, the view turns to
  // kRunCaptures and shows the first. A later setTensor with another tensor than the run's
  // drops it. Null: none.
  void setRunValidation(std::shared_ptr<const core::RunOutcome> outcome);
  std::shared_ptr<const core::RunOutcome> runValidation() const { return run_; }
  // The run's validation captures kept (RunOutcome::validation_samples), the one shown (-1:
  // none), and showing another (kRunCaptures).
  int sampleCount() const;
  int selectedSample() const { return sample_; }
  void selectSample(int index);
  // The report's estimate per class of light (one row per class), and the run's captures (one
  // row per sample: index, class, error, noise floor; Qt::UserRole holds the raw figures).
  QTableWidget* classTable() const;
  QTableWidget* sampleTable() const;
  // The latest result (null before the first) and whether it answers the latest request.
  const ValidationResult* result() const { return result_.get(); }
  bool upToDate() const { return !worker_.busy() && result_ != nullptr; }

 public slots:
  void validate();

 signals:
  void validated(double relative_rms);
  void validationFailed(const QString& message);

 private:
  void buildUi();
  void showResult(std::shared_ptr<const ValidationResult> r);
  // Shows why the validation cannot run and emits validationFailed.
  void fail(const QString& msg);
  void redraw();
  core::Image currentPattern() const;
  void validateOnRig();
  void finish(uint64_t gen, std::shared_ptr<ValidationResult> r, const QString& error,
              std::shared_ptr<const core::HierarchicalTensor> tensor);
  // Shows the run's sample `sample_` (kRunCaptures).
  void showSample();
  void updateRunPanel();
  void drawRunSample(const ValidationResult& r, const core::Block& view);

  std::shared_ptr<const AcquisitionSource> source_;
  std::shared_ptr<core::Measurement> lab_;  // used on the worker thread only
  std::shared_ptr<const core::HierarchicalTensor> tensor_;
  std::shared_ptr<const core::Image> painted_;
  std::shared_ptr<const ValidationResult> result_;
  ViewLayout layout_;
  PatternChoice choice_ = kPainted;
  int view_tile_ = -1;
  DeviceChoice devices_;
  bool devices_in_use_ = false;
  std::shared_ptr<const core::RunOutcome> run_;
  int sample_ = -1;

  QComboBox* pattern_combo_ = nullptr;
  QComboBox* view_combo_ = nullptr;
  QPushButton* run_button_ = nullptr;
  QLabel* metrics_ = nullptr;
  RunValidationPanel* run_panel_ = nullptr;  // the run's validation (kRunCaptures)
  ImageView* truth_view_ = nullptr;
  ImageView* capture_view_ = nullptr;
  ImageView* prediction_view_ = nullptr;
  ImageView* difference_view_ = nullptr;

  JobWorker worker_;  // last: joined first
};

}  // namespace sp::ui
