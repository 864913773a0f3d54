#include "ui/acquisition/setup_checklist.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <utility>

#include "core/base/format.h"
#include "core/calib/calibration_file.h"
#include "core/engine/forwarding_measurement.h"
#include "ui/common/metatypes.h"
#include "ui/devices/device_lease.h"

#if defined(SP_UI_HAVE_HW)
#include "hw/rig/loopback.h"
#endif

namespace sp::ui {

using core::Format;

namespace {

constexpr const char* kTitles[kCheckItems] = {"Exposure", "Projector settle delay",
                                              "Coaxial alignment", "Symmetry spot check",
                                              "Capture time"};

// The q-quantile (0..1) of `v` (reordered); 0 for none.
double QuantileOf(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

CheckResult Verdict(CheckItem item, const std::vector<std::string>& why, std::string figures) {
  CheckResult r;
  r.item = item;
  r.ran = true;
  r.passed = why.empty();
  r.summary = std::move(figures);
  for (size_t k = 0; k < why.size(); ++k) r.summary += (k == 0 ? ": " : "; ") + why[k];
  return r;
}

CheckResult Failed(CheckItem item, const std::string& why) {
  CheckResult r;
  r.item = item;
  r.ran = true;
  r.summary = why;
  return r;
}

// The hardware layer's virtual camera brings its own simulated projector.
bool SimulatedCamera(const QString& camera) {
  return camera == QLatin1String("virtual") || camera.startsWith(QLatin1String("virtual:"));
}

// "0.35 s", "4 min 10 s", "2 h 05 min".
std::string Duration(double s) {
  if (s < 60) return Format("%.3g s", s);
  if (s < 3600) return Format("%d min %02d s", int(s / 60), int(std::fmod(s, 60)));
  return Format("%d h %02d min", int(s / 3600), int(std::fmod(s, 3600) / 60));
}

// Times every capture of the measurement it forwards to, wall clock.
class TimedMeasurement : public core::ForwardingMeasurement {
 public:
  using ForwardingMeasurement::ForwardingMeasurement;
  core::Capture Acquire(const core::Pattern& pattern) override {
    const auto t0 = std::chrono::steady_clock::now();
    core::Capture c = inner().Acquire(pattern);
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return c;
  }
  std::vector<double> seconds;
};

}  // namespace

std::vector<CheckItem> AllCheckItems() {
  return {CheckItem::kExposure, CheckItem::kSettle, CheckItem::kAlignment, CheckItem::kSymmetry,
          CheckItem::kCaptureTime};
}

const char* CheckItemTitle(CheckItem item) { return kTitles[int(item)]; }

void SetupChecklistOptions::Check() const {
  auto must = [](bool ok, const char* field, const char* what, double value) {
    if (!ok) throw std::invalid_argument(Format("%s must be %s, not %g", field, what, value));
  };
  if (devices.virtual_lab())
    throw std::invalid_argument(
        "devices must be a camera other than the virtual lab's: the checklist is for devices");
  must(width > 0 && height > 0, "width and height", "at least 1 ray",
       double(std::min(width, height)));
  must(std::isfinite(exposure_us) && exposure_us >= 0, "exposure_us", "a finite time >= 0 us",
       exposure_us);
  must(max_white_fraction > 0 && max_white_fraction <= 1, "max_white_fraction", "in (0, 1]",
       max_white_fraction);
  must(min_white_fraction >= 0 && min_white_fraction < max_white_fraction, "min_white_fraction",
       "in [0, max_white_fraction)", min_white_fraction);
  must(max_saturated_share >= 0 && max_saturated_share < 1, "max_saturated_share", "in [0, 1)",
       max_saturated_share);
  must(max_zero_share >= 0 && max_zero_share < 1, "max_zero_share", "in [0, 1)", max_zero_share);
  must(dark_level_sigmas >= 0, "dark_level_sigmas", ">= 0", dark_level_sigmas);
  must(std::isfinite(settle_ms) && settle_ms >= 0, "settle_ms", "a finite time >= 0 ms", settle_ms);
  must(loopback_patterns >= 1, "loopback_patterns", "at least 1", loopback_patterns);
  must(timing_captures >= 1, "timing_captures", "at least 1", timing_captures);
}

ChecklistKey KeyOf(const SetupChecklistOptions& o) {
  return ChecklistKey{o.devices, o.width, o.height, o.exposure_us};
}

ChecklistResult::ChecklistResult() : ChecklistResult(ChecklistKey{}) {}

ChecklistResult::ChecklistResult(ChecklistKey k) : key(std::move(k)) {
  for (int i = 0; i < kCheckItems; ++i) {
    items[size_t(i)].item = CheckItem(i);
    items[size_t(i)].summary = "not checked yet";
  }
}

bool ChecklistResult::passed() const {
  for (const CheckResult& r : items)
    if (!r.ran || !r.passed) return false;
  return true;
}

std::string ChecklistResult::FailedTitles() const {
  std::string out;
  for (const CheckResult& r : items)
    if (r.ran && !r.passed) out += (out.empty() ? "" : ", ") + std::string(CheckItemTitle(r.item));
  return out;
}

CheckResult CheckExposure(core::RawRig& rig, const SetupChecklistOptions& o, ExposureFigures* f) {
  const core::CameraModelOptions& cam = rig.camera_model();
  const core::RigIdentity id = rig.identity();
  const int64_t np = int64_t(id.projector_width) * id.projector_height;
  const double t = o.exposure_us > 0 ? o.exposure_us : cam.base_exposure_us;
  rig.Show(core::Image::Ones(np, 1));
  const core::Frame white = rig.Expose(t);
  rig.Show(core::Image::Zero(np, 1));
  const core::Frame black = rig.Expose(t);

  ExposureFigures x;
  x.exposure_us = white.exposure_us;
  x.dark_level_dn = cam.dark_level_dn;
  x.saturation_dn = cam.saturation_dn();
  // The noise model's read noise in DN (gain_e_per_dn > 0 by the model's own check).
  x.read_noise_dn = cam.read_noise_e / cam.gain_e_per_dn;
  const double usable = std::max(1.0, x.saturation_dn - x.dark_level_dn);
  std::vector<double> v(size_t(white.dn.size()));
  int64_t saturated = 0;
  for (Eigen::Index i = 0; i < white.dn.size(); ++i) {
    v[size_t(i)] = double(white.dn.data()[i]) - x.dark_level_dn;
    if (core::IsSaturated(white.dn.data()[i], cam)) ++saturated;
  }
  x.white_p99_fraction = QuantileOf(v, 0.99) / usable;
  x.saturated_share = double(saturated) / double(std::max<Eigen::Index>(1, white.dn.size()));
  v.assign(size_t(black.dn.size()), 0);
  int64_t zeros = 0;
  for (Eigen::Index i = 0; i < black.dn.size(); ++i) {
    v[size_t(i)] = double(black.dn.data()[i]);
    if (black.dn.data()[i] == 0) ++zeros;
  }
  x.black_median_dn = QuantileOf(v, 0.5);
  x.black_zero_share = double(zeros) / double(std::max<Eigen::Index>(1, black.dn.size()));
  if (f) *f = x;

  std::vector<std::string> why;
  if (x.saturated_share > o.max_saturated_share)
    why.push_back(Format("%.2f%% of the white image saturates: shorten the exposure",
                         100 * x.saturated_share));
  else if (x.white_p99_fraction > o.max_white_fraction)
    why.push_back(
        Format("white's 99th percentile is above %.0f%% of the range, at the edge of "
               "saturation: shorten the exposure",
               100 * o.max_white_fraction));
  else if (x.white_p99_fraction < o.min_white_fraction)
    why.push_back(
        Format("white reaches only %.1f%% of the range: check that the projector lights "
               "the scene, or lengthen the exposure",
               100 * x.white_p99_fraction));
  if (x.black_zero_share > o.max_zero_share)
    why.push_back(
        Format("%.1f%% of the black image is clipped at 0 DN, so the black-level frame "
               "cannot be measured: raise the camera's black level (offset)",
               100 * x.black_zero_share));
  else if (x.black_median_dn < x.dark_level_dn - o.dark_level_sigmas * x.read_noise_dn)
    why.push_back(
        Format("the black image sits below the camera's dark level of %.1f DN: the "
               "camera's black level (offset) is lower than its noise model assumes; "
               "raise it, or calibrate the camera's noise",
               x.dark_level_dn));
  return Verdict(
      CheckItem::kExposure, why,
      Format("exposure %.0f us: white p99 at %.1f%% of the usable range (%.0f to %.0f DN), "
             "%.2f%% saturated; black median %.1f DN, %.1f DN above 0 DN and %+.1f DN over the "
             "dark level (%.1f DN), %.2f%% at 0 DN",
             x.exposure_us, 100 * x.white_p99_fraction, x.dark_level_dn, x.saturation_dn,
             100 * x.saturated_share, x.black_median_dn, x.black_median_dn,
             x.black_median_dn - x.dark_level_dn, x.dark_level_dn, 100 * x.black_zero_share));
}

CheckResult CheckSettle(const SetupChecklistOptions& o, SettleFigures* f) {
  const CheckItem item = CheckItem::kSettle;
  if (SimulatedCamera(o.devices.camera)) {
    CheckResult r;
    r.item = item;
    r.ran = r.passed = true;
    r.applies = false;
    r.summary =
        "does not apply: the virtual camera's simulated projector presents each pattern at once";
    return r;
  }
  if (o.devices.screen == QLatin1String("virtual"))
    return Failed(item, "camera '" + o.devices.camera.toStdString() +
                            "' cannot see the virtual lab's projector: choose the screen the "
                            "projector is connected to in the devices panel");
#if defined(SP_UI_HAVE_HW)
  hw::LoopbackOptions lo;
  lo.screen = o.devices.screen.toStdString();
  lo.patterns = o.loopback_patterns;
  hw::LoopbackReport report;
  try {
    report = hw::RunLoopback(lo);
  } catch (const std::exception& e) {
    return Failed(item, std::string("the display loopback cannot run: ") + e.what());
  }
  SettleFigures x;
  x.patterns = report.patterns;
  x.exact = report.exact;
  x.latency_max_ms = report.latency_max_ms;
  x.recommended_settle_ms = report.recommended_settle_ms;
  x.settle_ms = o.settle_ms;
  if (f) *f = x;
  std::vector<std::string> why;
  if (!report.passed())
    why.push_back(
        Format("%d of %d patterns never showed pixel for pixel (up to %lld pixels "
               "differ): turn off the screen's scaling and colour processing",
               x.patterns - x.exact, x.patterns, static_cast<long long>(report.worst_mismatch)));
  if (x.recommended_settle_ms > x.settle_ms)
    why.push_back(
        Format("the display path needs %.0f ms, more than the %.0f ms the acquisition "
               "waits",
               x.recommended_settle_ms, x.settle_ms));
  return Verdict(item, why,
                 Format("screen %s: %d of %d patterns exact, latency up to %.0f ms; the display "
                        "path needs a settle delay of %.0f ms, the acquisition waits %.0f ms (add "
                        "the projector's own latency, which a screen grab cannot see)",
                        report.screen.c_str(), x.exact, x.patterns, x.latency_max_ms,
                        x.recommended_settle_ms, x.settle_ms));
#else
  (void)f;
  return Failed(item, "the hardware layer is not part of this build: no display loopback");
#endif
}

CheckResult CheckAlignment(core::RawRig& rig, const SetupChecklistOptions& o, AlignmentFigures* f) {
  core::ExposureOptions eo;
  eo.views_x = eo.views_y = 1;  // a plain coaxial rig: one view
  const core::ExposureResult exposure = core::RunExposureStep(rig, eo);
  if (exposure.lit_pixels == 0)
    return Failed(CheckItem::kAlignment,
                  "no camera pixel is lit by the projector: point the projector at the scene and "
                  "check its input, then redo");
  const core::AlignmentResult a = core::RunAlignmentStep(rig, exposure, o.alignment);
  AlignmentFigures x;
  x.dots = a.dots;
  x.found = a.found;
  x.misalignment_px = a.misalignment_px;
  x.spread_px = a.spread_px;
  if (f) *f = x;
  CheckResult r;
  r.item = CheckItem::kAlignment;
  r.ran = true;
  r.passed = a.report.passed;
  r.summary = a.report.summary;
  return r;
}

CheckResult CheckSymmetry(core::Measurement& m, const std::vector<core::Block>& tiles,
                          const SetupChecklistOptions& o, SymmetryFigures* f,
                          std::vector<double>* capture_s) {
  TimedMeasurement timed(m);
  const core::SymmetryResult s = core::MeasureSymmetry(
      timed, core::SymmetryBlocks(tiles, m.width(), m.height(), o.symmetry), o.symmetry, 0);
  if (capture_s && timed.seconds.size() > 1)
    capture_s->assign(timed.seconds.begin() + 1, timed.seconds.end());
  SymmetryFigures x;
  x.blocks = int(s.blocks.size());
  x.pairs = s.pairs;
  x.asymmetry = s.asymmetry;
  if (f) *f = x;
  CheckResult r;
  r.item = CheckItem::kSymmetry;
  r.ran = true;
  r.passed = s.report.passed;
  r.summary = s.report.summary;
  return r;
}

std::vector<double> TimeCaptures(core::Measurement& m, int captures) {
  TimedMeasurement timed(m);
  const core::Pattern flood = core::Pattern::Blocks({core::Block{0, 0, m.width(), m.height()}});
  for (int k = 0; k <= captures; ++k) timed.Acquire(flood);
  return std::vector<double>(timed.seconds.begin() + 1, timed.seconds.end());
}

CheckResult EstimateCaptureTime(const std::vector<double>& capture_s, int64_t rays,
                                const SetupChecklistOptions& o, CaptureTimeFigures* f) {
  const CheckItem item = CheckItem::kCaptureTime;
  if (capture_s.empty()) return Failed(item, "no capture was timed");
  CaptureTimeFigures x;
  x.timed = int(capture_s.size());
  for (double s : capture_s) x.capture_s += s;
  x.capture_s /= x.timed;
  const char* method = core::MethodName(o.method);
  std::string count;
  if (o.method == core::Method::kBrute) {
    x.patterns = rays;
    count = Format("brute force takes exactly %lld patterns (one per ray)",
                   static_cast<long long>(rays));
  } else if (o.method == core::Method::kLanczos) {
    x.patterns = o.lanczos_budget + o.validation_captures;
    count = Format("lanczos takes its budget of %lld patterns",
                   static_cast<long long>(o.lanczos_budget));
  } else {
    x.patterns = rays + o.validation_captures;
    x.upper_bound = true;
    count = Format(
        "%s's pattern count is known only as it runs; brute force's %lld patterns "
        "(one per ray) are the bound given",
        method, static_cast<long long>(rays));
  }
  if (o.method != core::Method::kBrute && o.validation_captures > 0)
    count += Format(", plus %d validation captures", o.validation_captures);
  x.total_s = x.capture_s * double(x.patterns);
  if (f) *f = x;
  CheckResult r;
  r.item = item;
  r.ran = r.passed = true;
  r.summary = Format("one HDR capture takes %s (wall clock, mean of %d); ",
                     Duration(x.capture_s).c_str(), x.timed) +
              count + ": " + (x.upper_bound ? "at most about " : "about ") + Duration(x.total_s) +
              " of captures";
  return r;
}

// ---- SetupChecklistRunner ----------------------------------------------------------------------

SetupChecklistRunner::SetupChecklistRunner(QObject* parent)
    : QObject(parent), rig_opener_(OpenRigForAcquisition) {}

// The worker (the last member) is joined first; the devices are then destroyed here, on the GUI
// thread.
SetupChecklistRunner::~SetupChecklistRunner() { cancelled_ = true; }

void SetupChecklistRunner::setRigOpener(RigOpener opener) {
  rig_opener_ = opener ? std::move(opener) : RigOpener(OpenRigForAcquisition);
}

void SetupChecklistRunner::reset(const ChecklistKey& key) {
  if (!running_) result_ = ChecklistResult(key);
}

void SetupChecklistRunner::run(const SetupChecklistOptions& options,
                               const std::vector<CheckItem>& items) {
  if (running_) return;
  options_ = options;
  if (result_.key != KeyOf(options)) result_ = ChecklistResult(KeyOf(options));
  running_ = true;
  cancelled_ = false;
  try {
    options.Check();
  } catch (const std::invalid_argument& e) {
    for (CheckItem i : items) {
      result_.item(i) = Failed(i, std::string("bad option: ") + e.what());
      emit itemFinished(int(i));
    }
    done();
    return;
  }
  pending_ = items;
  // The live preview lets go of the camera and the projector's screen for the whole checklist
  // (the loopback's window included, which rig_measurement.h does not open).
  lease_ = std::make_unique<DeviceLease>();
  PostTo(this, [this] { next(); });
}

void SetupChecklistRunner::cancel() {
  cancelled_ = true;
  pending_.clear();
}

bool SetupChecklistRunner::take(CheckItem item) {
  auto it = std::find(pending_.begin(), pending_.end(), item);
  if (it == pending_.end()) return false;
  pending_.erase(it);
  return true;
}

void SetupChecklistRunner::next() {
  if (cancelled_) pending_.clear();
  // The loopback first: it opens a window on the projector's screen, where the checklist's own
  // devices must not have one.
  if (take(CheckItem::kSettle)) {
    emit itemStarted(int(CheckItem::kSettle));
    result_.item(CheckItem::kSettle) = CheckSettle(options_, &result_.settle);
    emit itemFinished(int(CheckItem::kSettle));
    PostTo(this, [this] { next(); });
    return;
  }
  const bool exposure = take(CheckItem::kExposure), alignment = take(CheckItem::kAlignment);
  if (exposure || alignment) {
    runRawGroup(exposure, alignment);
    return;
  }
  const bool symmetry = take(CheckItem::kSymmetry), timing = take(CheckItem::kCaptureTime);
  if (symmetry || timing) {
    runRigGroup(symmetry, timing);
    return;
  }
  done();
}

void SetupChecklistRunner::failOpen(const std::vector<CheckItem>& items, const std::string& why) {
  for (CheckItem i : items) {
    result_.item(i) = Failed(i, "cannot open the devices: " + why);
    emit itemFinished(int(i));
  }
  PostTo(this, [this] { next(); });
}

void SetupChecklistRunner::runRawGroup(bool exposure, bool alignment) {
  std::vector<CheckItem> items;
  if (exposure) items.push_back(CheckItem::kExposure);
  if (alignment) items.push_back(CheckItem::kAlignment);
  for (CheckItem i : items) emit itemStarted(int(i));
  try {
    raw_ = OpenRawRigFor(options_.devices, {}, nullptr);
  } catch (const std::exception& e) {
    failOpen(items, e.what());
    return;
  }
  core::RawRig* rig = raw_.get();
  const SetupChecklistOptions o = options_;
  worker_.Submit([this, rig, o, exposure, alignment](uint64_t) {
    if (exposure) {
      ExposureFigures f;
      CheckResult r;
      try {
        r = CheckExposure(*rig, o, &f);
      } catch (const std::exception& e) {
        r = Failed(CheckItem::kExposure, e.what());
      }
      PostTo(this, [this, r, f] {
        result_.exposure = f;
        result_.item(CheckItem::kExposure) = r;
        emit itemFinished(int(CheckItem::kExposure));
      });
    }
    if (alignment && !cancelled_) {
      AlignmentFigures f;
      CheckResult r;
      try {
        r = CheckAlignment(*rig, o, &f);
      } catch (const std::exception& e) {
        r = Failed(CheckItem::kAlignment, e.what());
      }
      PostTo(this, [this, r, f] {
        result_.alignment = f;
        result_.item(CheckItem::kAlignment) = r;
        emit itemFinished(int(CheckItem::kAlignment));
      });
    }
    PostTo(this, [this] {
      raw_.reset();  // on the GUI thread, before the next devices open
      next();
    });
  });
}

void SetupChecklistRunner::runRigGroup(bool symmetry, bool timing) {
  std::vector<CheckItem> items;
  if (symmetry) items.push_back(CheckItem::kSymmetry);
  if (timing) items.push_back(CheckItem::kCaptureTime);
  for (CheckItem i : items) emit itemStarted(int(i));
  try {
    rig_ = rig_opener_(options_.devices, options_.width, options_.height);
    if (!rig_.measurement) throw std::runtime_error("no rig was opened");
  } catch (const std::exception& e) {
    rig_ = RigMeasurement{};
    failOpen(items, e.what());
    return;
  }
  core::Measurement* m = rig_.measurement.get();
  // The views the symmetry check samples: the calibration's, or the whole ray space.
  std::vector<core::Block> tiles;
  if (!options_.devices.calibration.isEmpty()) {
    try {
      for (const core::ViewCalibration& v :
           core::ReadCalibration(options_.devices.calibration.toStdString()).views)
        tiles.push_back(v.tile);
    } catch (const std::exception&) {
      tiles.clear();  // the rig opened with it: not expected; the whole ray space then
    }
  }
  if (tiles.empty()) tiles.push_back(core::Block{0, 0, m->width(), m->height()});
  const SetupChecklistOptions o = options_;
  worker_.Submit([this, m, tiles, o, symmetry, timing](uint64_t) {
    std::vector<double> seconds;
    if (symmetry) {
      SymmetryFigures f;
      CheckResult r;
      try {
        r = CheckSymmetry(*m, tiles, o, &f, &seconds);
      } catch (const std::exception& e) {
        r = Failed(CheckItem::kSymmetry, e.what());
      }
      PostTo(this, [this, r, f] {
        result_.symmetry = f;
        result_.item(CheckItem::kSymmetry) = r;
        emit itemFinished(int(CheckItem::kSymmetry));
      });
    }
    if (timing && !cancelled_) {
      CaptureTimeFigures f;
      CheckResult r;
      try {
        if (seconds.empty()) seconds = TimeCaptures(*m, o.timing_captures);
        r = EstimateCaptureTime(seconds, int64_t(m->width()) * m->height(), o, &f);
      } catch (const std::exception& e) {
        r = Failed(CheckItem::kCaptureTime, e.what());
      }
      PostTo(this, [this, r, f] {
        result_.capture_time = f;
        result_.item(CheckItem::kCaptureTime) = r;
        emit itemFinished(int(CheckItem::kCaptureTime));
      });
    }
    PostTo(this, [this] {
      rig_ = RigMeasurement{};  // on the GUI thread
      next();
    });
  });
}

void SetupChecklistRunner::done() {
  running_ = false;
  lease_.reset();
  emit finished();
}

}  // namespace sp::ui
