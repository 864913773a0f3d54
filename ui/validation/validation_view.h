#pragma once

#include <QWidget>
#include <memory>

#include "ui/common/job_worker.h"
#include "ui/common/metatypes.h"
#include "ui/devices/device_choice.h"
#include "ui/session/acquisition_source.h"

QT_BEGIN_NAMESPACE
class QComboBox;
class QLabel;
class QPushButton;
QT_END_NAMESPACE

namespace sp::ui {

class ImageView;

// What a validation computed for one pattern.
struct ValidationResult {
  int width = 0;
  int height = 0;
  core::Image pattern;      // the pattern (rays x 1 or rays x 3)
  core::Image truth;        // the lab's noise-free T p
  core::Image capture;      // a noisy HDR capture of the same pattern through the virtual lab
  core::Image prediction;   // the tensor's relit image
  double relative_rms = 0;  // ||prediction - truth|| / ||truth||
  double capture_relative_rms = 0;  // ||capture - truth|| / ||truth||: the camera's own noise
  double rms = 0;                   // RMS of prediction - truth per pixel and channel, units of T
  double capture_s = 0;             // simulated time of the capture
  // True when the pattern went through the rig: `truth` is then the rig's capture (there is no
  // exact image), `capture` the same, and the errors are against it.
  bool through_rig = false;
};

// The validation view (the paper's Fig. 1 b against c): one pattern through the virtual lab —
// its exact ground truth and a noisy capture — or, with hardware devices chosen (setDevices),
// through a hw::Rig over them, beside the tensor's relit prediction, with the difference image
// and the RMS error. The pattern is the one painted in the relighting view or a test pattern.
// Computation runs on a worker thread with its own virtual lab or rig (never the measurement an
// acquisition uses; do not validate on a rig while it acquires); the newest request wins.
//
//   ValidationView v;
//   v.setSource(source); v.setTensor(tensor, layout);
//   v.validate();                       // -> validated(relative_rms)
//
// GUI thread only.
class ValidationView : public QWidget {
  Q_OBJECT

 public:
  enum PatternChoice { kPainted, kFloodlit, kBar, kBlocks, kRandom };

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

  QComboBox* pattern_combo_ = nullptr;
  QComboBox* view_combo_ = nullptr;
  QPushButton* run_button_ = nullptr;
  QLabel* metrics_ = nullptr;
  ImageView* truth_view_ = nullptr;
  ImageView* capture_view_ = nullptr;
  ImageView* prediction_view_ = nullptr;
  ImageView* difference_view_ = nullptr;

  JobWorker worker_;  // last: joined first
};

}  // namespace sp::ui
