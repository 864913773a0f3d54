#pragma once

#include <QObject>
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/calib/calibration_steps.h"
#include "core/engine/measurement.h"
#include "core/engine/method.h"
#include "ui/common/job_worker.h"
#include "ui/devices/device_choice.h"
#include "ui/devices/rig_measurement.h"

namespace sp::ui {

class DeviceLease;

// The set-up checklist run before an acquisition on devices (a camera other than the virtual
// lab's): the items, their options and figures, the check of each item over the devices, and
// the runner that takes the devices through them.
//
//   SetupChecklistRunner runner;
//   runner.run(options, AllCheckItems());   // -> itemFinished(item) ..., finished()
//   if (runner.result().passed()) ...
//
// The check functions are Qt-free and say which thread may call them; the runner is GUI-thread.

// The items, in the order they run.
enum class CheckItem {
  kExposure,     // the white image below saturation, the black above the dark level
  kSettle,       // the projector's settle delay, by the display loopback
  kAlignment,    // coaxial alignment of camera and projector (core::RunAlignmentStep)
  kSymmetry,     // a_ij = a_ji on a few blocks of rays (core::MeasureSymmetry)
  kCaptureTime,  // the seconds of one capture, and of the acquisition
};
inline constexpr int kCheckItems = 5;
// Every item, in order.
std::vector<CheckItem> AllCheckItems();
// The item's title as the checklist shows it ("Exposure", "Projector settle delay", ...).
const char* CheckItemTitle(CheckItem item);

// What the checklist checks, and against what.
struct SetupChecklistOptions {
  DeviceChoice devices;  // the devices of the acquisition (not the virtual lab's)
  int width = 0;         // the acquisition's ray space, rays (a calibration's own size wins)
  int height = 0;
  double exposure_us = 0;  // the HDR bracket's base exposure, us; 0: the rig's default
  core::Method method = core::Method::kSymmetric;  // the acquisition's method
  int64_t lanczos_budget = 200;  // Lanczos' pattern budget (its known pattern count)
  int validation_captures = 0;   // validation patterns captured after the run
  // Exposure: the white image's 99th percentile at most this share of the usable range
  // (saturation minus the dark level), and at least the smallest (a projector that lights the
  // scene at all); at most this share of its values saturated.
  double max_white_fraction = 0.95;
  double min_white_fraction = 0.02;
  double max_saturated_share = 1e-3;
  // Exposure: at most this share of the black image's values at 0 DN (clipped: the black-level
  // frame then cannot be measured), and its median no lower than the camera's dark level less
  // this many read-noise deviations.
  double max_zero_share = 0.01;
  double dark_level_sigmas = 3;
  double settle_ms = 100;     // the settle delay the acquisition's projector waits, ms
  int loopback_patterns = 6;  // patterns the display loopback shows and checks
  core::AlignmentOptions alignment;
  core::SymmetryOptions symmetry;
  int timing_captures = 3;  // captures timed when the capture time is checked on its own
  // Throws std::invalid_argument naming the bad field and its value.
  void Check() const;
};

// One item's verdict: whether it ran, passed or does not apply (which counts as passed), and a
// sentence with its numbers and, on failure, why and what to do.
struct CheckResult {
  CheckItem item = CheckItem::kExposure;
  bool ran = false;
  bool passed = false;
  bool applies = true;  // false: the item does not apply to these devices (passed)
  std::string summary;
};

// The figures of each item (0 until it ran).
struct ExposureFigures {
  double exposure_us = 0;         // as the camera applied it
  double white_p99_fraction = 0;  // white's 99th percentile above the dark level, share of usable
  double saturated_share = 0;     // share of the white image's values saturated
  double black_median_dn = 0;     // the black image's median, DN
  double black_zero_share = 0;    // share of the black image's values at 0 DN
  double dark_level_dn = 0;       // the camera's dark level (its noise model), DN
  double read_noise_dn = 0;       // its read noise, DN
  double saturation_dn = 0;       // where a value counts as saturated, DN
};
struct SettleFigures {
  int patterns = 0;  // loopback patterns shown
  int exact = 0;     // shown pixel for pixel
  double latency_max_ms = 0;
  double recommended_settle_ms = 0;
  double settle_ms = 0;  // what the acquisition waits
};
struct AlignmentFigures {
  int dots = 0;
  int found = 0;
  double misalignment_px = 0;
  double spread_px = 0;
};
struct SymmetryFigures {
  int blocks = 0;
  int pairs = 0;
  double asymmetry = 0;  // the residual, share
};
struct CaptureTimeFigures {
  double capture_s = 0;  // one HDR capture, wall-clock seconds (mean of the timed ones)
  int timed = 0;         // captures timed
  // Patterns of the acquisition: brute force's exactly, Lanczos' budget; for the hierarchical
  // methods (known only as they run) brute force's, as the upper bound (`upper_bound`).
  int64_t patterns = 0;
  bool upper_bound = false;
  double total_s = 0;  // capture_s x patterns
};

// The devices, size and exposure a checklist result is for: a change of any makes it stale.
struct ChecklistKey {
  DeviceChoice devices;
  int width = 0;
  int height = 0;
  double exposure_us = 0;
  bool operator==(const ChecklistKey& o) const {
    return devices == o.devices && width == o.width && height == o.height &&
           exposure_us == o.exposure_us;
  }
  bool operator!=(const ChecklistKey& o) const { return !(*this == o); }
};
ChecklistKey KeyOf(const SetupChecklistOptions& options);

// The checklist's state: every item, whether run or not, and their figures. A plain value.
struct ChecklistResult {
  ChecklistResult();
  explicit ChecklistResult(ChecklistKey key);
  ChecklistKey key;
  std::array<CheckResult, kCheckItems> items;  // indexed by CheckItem
  ExposureFigures exposure;
  SettleFigures settle;
  AlignmentFigures alignment;
  SymmetryFigures symmetry;
  CaptureTimeFigures capture_time;

  const CheckResult& item(CheckItem i) const { return items[size_t(i)]; }
  CheckResult& item(CheckItem i) { return items[size_t(i)]; }
  // True when every item ran and passed (or does not apply).
  bool passed() const;
  // The items that ran and failed, by title ("Exposure, Coaxial alignment"); empty if none.
  std::string FailedTitles() const;
};

// ---- The checks, one item each ---------------------------------------------------------------

// White (projector fully on) and black (projector showing black) at options.exposure_us (0: the
// rig's base exposure). Any thread but the GUI thread when the projector is a window; throws
// what the rig throws (a device fault).
CheckResult CheckExposure(core::RawRig& rig, const SetupChecklistOptions& options,
                          ExposureFigures* figures);
// The display loopback on the devices' projector screen (hw::RunLoopback), or "does not apply"
// for the hardware layer's virtual camera's simulated projector. GUI thread of a
// QGuiApplication, with no projector window open on that screen; never throws (a screen not
// there fails the item, saying so).
CheckResult CheckSettle(const SetupChecklistOptions& options, SettleFigures* figures);
// The calibration's exposure step over the plain coaxial rig (one view), then its alignment
// step. Same threads as CheckExposure.
CheckResult CheckAlignment(core::RawRig& rig, const SetupChecklistOptions& options,
                           AlignmentFigures* figures);
// The symmetry check over the acquisition's measurement, in `tiles` (its views: the
// calibration's, or the whole ray space); `capture_s` gets the wall-clock seconds of each
// capture after the first (which also takes the rig's black-level frame). The measurement's
// thread; throws what it throws.
CheckResult CheckSymmetry(core::Measurement& measurement, const std::vector<core::Block>& tiles,
                          const SetupChecklistOptions& options, SymmetryFigures* figures,
                          std::vector<double>* capture_s);
// Wall-clock seconds of `captures` floodlit captures through `measurement`, after one untimed
// (the black-level frame). The measurement's thread; throws what it throws.
std::vector<double> TimeCaptures(core::Measurement& measurement, int captures);
// The estimate from the timed captures and the acquisition's pattern count over `rays` rays.
// Any thread.
CheckResult EstimateCaptureTime(const std::vector<double>& capture_s, int64_t rays,
                                const SetupChecklistOptions& options, CaptureTimeFigures* figures);

// ---- The runner ------------------------------------------------------------------------------

// Takes the devices through the chosen items: the loopback on the GUI thread first (before any
// projector window of the checklist is open), then the devices seen raw (OpenRawRigFor) for
// exposure and alignment, released, then the acquisition's rig (the RigOpener) for symmetry and
// capture time, released; the captures run on a worker thread. The devices are opened and
// destroyed on the GUI thread, one set at a time. An item whose devices cannot be opened fails
// with the reason. Results for other devices, size or exposure than the last run's start anew.
// GUI thread only.
class SetupChecklistRunner : public QObject {
  Q_OBJECT

 public:
  explicit SetupChecklistRunner(QObject* parent = nullptr);
  ~SetupChecklistRunner() override;

  // How the acquisition's rig is opened (default: OpenRigForAcquisition).
  void setRigOpener(RigOpener opener);
  // Runs `items` (others keep their results); does nothing while running. Returns at once.
  void run(const SetupChecklistOptions& options, const std::vector<CheckItem>& items);
  // Stops after the item in progress; its devices are released when it ends.
  void cancel();
  bool running() const { return running_; }
  const ChecklistResult& result() const { return result_; }
  // Forgets every result (a new key).
  void reset(const ChecklistKey& key);

 signals:
  void itemStarted(int item);   // a CheckItem
  void itemFinished(int item);  // result() holds it
  void finished();              // the run ended (done or cancelled); the devices are released

 private:
  void next();
  bool take(CheckItem item);  // removes `item` from the pending ones; true if it was there
  void runRawGroup(bool exposure, bool alignment);
  void runRigGroup(bool symmetry, bool capture_time);
  void failOpen(const std::vector<CheckItem>& items, const std::string& why);
  void done();

  SetupChecklistOptions options_;
  ChecklistResult result_;
  std::vector<CheckItem> pending_;
  bool running_ = false;
  std::atomic<bool> cancelled_{false};
  RigOpener rig_opener_;
  std::shared_ptr<core::RawRig> raw_;  // the devices seen raw, while their items run
  RigMeasurement rig_;                 // the acquisition's rig, while its items run
  std::unique_ptr<DeviceLease> lease_;  // while it runs: the live preview lets go of the devices
  JobWorker worker_;                   // last: joined first
};

}  // namespace sp::ui
