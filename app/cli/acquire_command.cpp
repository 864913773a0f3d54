#include <QGuiApplication>
#include <signal.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/cli/commands.h"
#include "app/cli/option_checks.h"
#include "app/cli/progress_line.h"
#include "app/cli/rig_options.h"
#include "app/cli/scene_source.h"
#include "core/eval/acquisition_report.h"
#include "core/eval/method_runner.h"
#include "core/eval/self_validation.h"
#include "core/engine/forwarding_measurement.h"
#include "core/run/run_controller.h"
#include "core/io/atomic_file.h"
#include "core/io/capture_journal.h"
#include "core/io/tensor_file.h"
#include "core/calib/calibrated_measurement.h"
#include "core/calib/calibration_file.h"
#include "core/calib/mirror_rig.h"
#include "core/lab/virtual_lab.h"
#include "hw/rig/device_raw_rig.h"
#include "hw/rig/rig_setup.h"
#include "hw/screen/gui_thread.h"

namespace sp::app {

namespace {

struct AcquireArgs {
  SceneSpec scene;
  std::string method = "symmetric";
  std::string test = "noise-aware";
  double tolerance = core::Rank1TestOptions{}.tolerance;
  double rms_threshold = 0;
  double noise_sigma = 0;
  double noise_relative = 0;
  bool rms_threshold_given = false;   // --rms-threshold was on the command line
  bool noise_sigma_given = false;     // --noise-sigma was
  bool noise_relative_given = false;  // --noise-relative was
  uint64_t seed = 1;
  bool symmetrize = false;
  double symmetry_tolerance = core::kSymmetryTolerance;
  int max_levels = -1;
  int64_t max_patterns = -1;
  int threads = 0;  // --threads
  std::string guard = "tighten";  // --guard: report, tighten or stop
  std::string unlit_child = "never";  // --unlit-child: never, when-needed or always
  int64_t budget = core::LanczosOptions{}.pattern_budget;
  bool count_only = false;
  std::string tensor_out;
  std::string json_out;
  std::string session;
  std::string calibration;
  double pace = 0;
  bool quiet = false;
  double progress_every_s = 10;
  hw::RigSetup rig;             // --camera and its settings: acquire on a rig instead of a scene
  std::string camera_noise;     // --camera-noise: a calibration whose camera noise an uncalibrated rig uses
  double device_wait_s = 300;   // --device-wait: longest wait for a device that went away, s
  int validate = core::ValidationOptions{}.captures;  // --validate K
  std::string validate_classes = "point,line,point,edge,point,line,block4,smooth";
};

// The validation options of --validate and --validate-classes; throws a sentence naming the
// option when a class does not exist.
core::ValidationOptions ValidationFromArgs(const AcquireArgs& args) {
  core::ValidationOptions v;
  v.captures = args.validate;
  v.classes.clear();
  std::stringstream list(args.validate_classes);
  for (std::string item; std::getline(list, item, ',');) {
    try {
      v.classes.push_back(core::ParseLightClass(item));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("--validate-classes: ") + e.what());
    }
  }
  return v;
}

// SIGINT or SIGTERM arrived during the acquisition: it stopped after the capture in progress
// (journaled when there is a session). Thrown by StopOnSignal; the engine and the validation
// pass it on, and the command's callback turns it into the message and the exit code.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal_number)
      : std::runtime_error("interrupted by signal " + std::to_string(signal_number)), signal_(signal_number) {}
  int signal_number() const { return signal_; }

 private:
  int signal_;
};

// The first stop signal received while StopSignals is installed (0: none). Written by the
// handler, read by the engine's thread and the fault watcher: a lock-free atomic, which a
// signal handler may touch.
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

extern "C" void OnStopSignal(int signal_number) {
  int none = 0;
  g_stop_signal.compare_exchange_strong(none, signal_number);
}

// Turns SIGINT and SIGTERM into a request to stop after the current capture while it lives,
// and restores the previous handlers when it goes. A signal the process ignores (a background
// job's SIGINT) stays ignored. The handler resets itself (SA_RESETHAND): the same signal again
// ends the process at once, as without the handler; the journal is crash-safe either way.
// Created and destroyed on the command's thread.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal.store(0);
    Install(SIGINT, &old_int_, &installed_int_);
    Install(SIGTERM, &old_term_, &installed_term_);
  }
  ~StopSignals() {
    if (installed_int_) ::sigaction(SIGINT, &old_int_, nullptr);
    if (installed_term_) ::sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // The signal received so far, 0 if none; any thread.
  static int received() { return g_stop_signal.load(); }
  // Throws Interrupted when a signal was received; any thread.
  static void ThrowIfReceived() {
    if (const int s = received()) throw Interrupted(s);
  }

 private:
  static void Install(int signal_number, struct sigaction* old, bool* installed) {
    struct sigaction current {};
    if (::sigaction(signal_number, nullptr, &current) != 0 || current.sa_handler == SIG_IGN) return;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART | SA_RESETHAND;  // no EINTR in the journal's writes
    *installed = ::sigaction(signal_number, &sa, old) == 0;
  }

  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
  bool installed_int_ = false;
  bool installed_term_ = false;
};

// Ends the acquisition at the first capture boundary after a stop signal: before a capture
// when the signal came while the engine was computing, after it (once the journal below has
// written it) when it came during the capture. On top of the journal; engine's thread.
class StopOnSignal : public core::ForwardingMeasurement {
 public:
  using ForwardingMeasurement::ForwardingMeasurement;
  core::Capture Acquire(const core::Pattern& pattern) override {
    StopSignals::ThrowIfReceived();
    core::Capture capture = ForwardingMeasurement::Acquire(pattern);
    StopSignals::ThrowIfReceived();
    return capture;
  }
};

// While it lives, cancels the waits inside a capture as soon as a stop signal arrives: the
// fault-tolerant measurement's wait for a device and the journal's wait for its session
// directory (a full disk), which would not end on their own. `cancels` are the waits' Cancel.
class CancelWaitOnSignal {
 public:
  explicit CancelWaitOnSignal(std::vector<std::function<void()>> cancels) {
    if (cancels.empty()) return;
    watcher_ = std::thread([this, cancels = std::move(cancels)] {
      std::unique_lock<std::mutex> lock(mutex_);
      while (!done_) {
        if (StopSignals::received()) {
          for (const auto& cancel : cancels) cancel();
          return;
        }
        wake_.wait_for(lock, std::chrono::milliseconds(50));
      }
    });
  }
  ~CancelWaitOnSignal() {
    if (!watcher_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    watcher_.join();
  }
  CancelWaitOnSignal(const CancelWaitOnSignal&) = delete;
  CancelWaitOnSignal& operator=(const CancelWaitOnSignal&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread watcher_;
};

// A session option as the command line spells it: `text` ("--tolerance 0.25", "--count-only")
// when the session or run has it, else only its `name` ("--count-only").
struct OptionText {
  std::string name;
  std::string text;
  bool present = true;
};

// "A", "A and B", "A, B and C".
std::string List(const std::vector<std::string>& parts) {
  std::string s;
  for (size_t i = 0; i < parts.size(); ++i) s += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  return s;
}

// "with --tolerance 0.25 and --seed 3", "without --count-only", or both: "with --seed 3, and
// without --count-only".
std::string WithWithout(const std::vector<OptionText>& options) {
  std::vector<std::string> with, without;
  for (const OptionText& o : options) (o.present ? with : without).push_back(o.present ? o.text : o.name);
  std::string s;
  if (!with.empty()) s = "with " + List(with);
  if (!without.empty()) s += (s.empty() ? "" : ", and ") + std::string("without ") + List(without);
  return s;
}

// The options that give a session's scene: "--scene NAME" or "--camera ID" (with
// "--projector-screen S"), and "--calibration FILE" when there is one; in the order scene,
// calibration. `source` as RunAcquire builds it.
std::vector<OptionText> SourceOptions(const std::string& source) {
  const std::string marker = " calibration:";
  const size_t at = source.find(marker);
  const std::string base = source.substr(0, at);
  std::vector<OptionText> o;
  if (base.rfind("rig:", 0) == 0) {
    const std::string rig = base.substr(4);
    const size_t screen = rig.find("@screen:");
    std::string text = "--camera " + rig.substr(0, screen);
    if (screen != std::string::npos) text += " --projector-screen " + rig.substr(screen + 8);
    o.push_back({"--camera", text, true});
  } else {
    o.push_back({"--scene", "--scene " + base, !base.empty()});
  }
  if (at != std::string::npos)
    o.push_back({"--calibration", "--calibration " + source.substr(at + marker.size()), true});
  else
    o.push_back({"--calibration", "", false});
  return o;
}

// The command-line option of a session identity's field or setup key (see RunAcquire's setup
// text) with its value; `value` empty when that side has no such key.
OptionText SessionOption(const std::string& field, const std::string& value) {
  struct Key {
    const char* key;
    const char* option;
    bool zero_is_absent;  // 0 means the option was not given (a flag, or "off")
  };
  static const Key keys[] = {
      {"size", "--size", false},           {"channels", "--channels", false},
      {"seed", "--seed", false},           {"method", "--method", false},
      {"test", "--test", false},           {"tolerance", "--tolerance", false},
      {"rms", "--rms-threshold", true},    {"max_levels", "--max-levels", false},
      {"max_patterns", "--max-patterns", false}, {"budget", "--budget", false},
      {"count_only", "--count-only", true}, {"noise_sigma", "--noise-sigma", true},
      {"noise_relative", "--noise-relative", true}, {"validate", "--validate", false},
      {"validate_classes", "--validate-classes", false}, {"guard", "--guard", false},
      {"unlit_child", "--unlit-child", false},
  };
  for (const Key& k : keys) {
    if (field != k.key) continue;
    const bool present = !value.empty() && !(k.zero_is_absent && value == "0");
    if (field == "count_only") return {k.option, k.option, present};
    return {k.option, std::string(k.option) + " " + value, present};
  }
  return {field, field + "=" + value, !value.empty()};  // a key this version does not know
}

// The refusal of a session started with other options, naming them as the command line does.
std::string MismatchMessage(const core::SessionMismatch& e) {
  const std::string& dir = e.directory();
  std::vector<OptionText> started, requested;
  for (const core::IdentityDifference& d : e.differences()) {
    if (d.field == "format")
      return "session " + dir + " was written as " + d.started + ", and this symphoto-cli reads only " +
             d.requested + ": give another --session directory";
    if (d.field == "scene") {
      const std::vector<OptionText> a = SourceOptions(d.started), b = SourceOptions(d.requested);
      for (size_t i = 0; i < a.size(); ++i) {
        if (a[i].present == b[i].present && a[i].text == b[i].text) continue;
        started.push_back(a[i]);
        requested.push_back(b[i]);
      }
      continue;
    }
    started.push_back(SessionOption(d.field, d.started));
    requested.push_back(SessionOption(d.field, d.requested));
  }
  if (started.empty()) return e.what();
  std::vector<std::string> has;
  for (const OptionText& o : requested) has.push_back(o.present ? o.text : "no " + o.name);
  return "session " + dir + " was started " + WithWithout(started) + "; this run has " + List(has) +
         ": rerun " + WithWithout(started) + ", or give another --session directory";
}

// Prints what happens while a device is away: the fault (what and where), that the
// acquisition waits and how to stop it, changes of the reason while waiting, and the return.
// The acquisition's progress line while it runs (null before and after): the fault and storage
// messages below erase it before they print.
ProgressLine* g_progress = nullptr;

void ClearProgress() {
  if (g_progress) g_progress->Clear();
}

core::FaultCallbacks PrintFaults(const AcquireArgs& args, hw::RigReconnector& reconnect,
                                 const core::FaultToleranceOptions& fo) {
  auto last = std::make_shared<std::string>();
  core::FaultCallbacks cb;
  cb.reconnect = [&reconnect](const core::DeviceFault& f) { reconnect(f); };
  const bool journal = !args.session.empty();
  cb.on_status = [last, journal, fo](core::FaultEvent e, const core::FaultStatus& s) {
    ClearProgress();
    if (e == core::FaultEvent::kPaused) {
      if (s.capture >= 0)
        std::printf("acquire: paused at capture %lld: %s\n", static_cast<long long>(s.capture + 1), s.message.c_str());
      else
        std::printf("acquire: paused: %s\n", s.message.c_str());
      char limit[64] = "until it is back";
      if (fo.give_up_after_s >= 0) std::snprintf(limit, sizeof limit, "for up to %g s", fo.give_up_after_s);
      std::printf("acquire: waiting for the %s to come back, retrying every %g s %s (Ctrl-C to stop; %s)\n",
                  s.device.c_str(), fo.retry_interval_ms / 1000.0, limit,
                  journal ? "the session journal keeps every captured frame"
                          : "without --session the frames captured so far are lost");
      *last = s.message;
    } else if (e == core::FaultEvent::kStillWaiting && s.message != *last) {
      std::printf("acquire: still waiting (%.0f s): %s\n", s.waited_s, s.message.c_str());
      *last = s.message;
    } else if (e == core::FaultEvent::kResumed) {
      std::printf("acquire: the %s is back after %.1f s; continuing\n", s.device.c_str(), s.waited_s);
    }
    std::fflush(stdout);
  };
  return cb;
}

// What someone can do about a storage fault's errno.
const char* StorageRemedy(int error) {
  switch (error) {
    case ENOSPC:
      return "free space on its disk";
#ifdef EDQUOT
    case EDQUOT:
      return "free space or raise the disk quota";
#endif
    case EACCES:
    case EPERM:
      return "make the directory writable";
    case EROFS:
      return "remount its file system read-write";
    default:
      return "check the disk";
  }
}

// Prints what happens while the session directory refuses frames (a full disk, a directory
// made read-only): the fault (the directory, the file, the error), that the acquisition waits
// and what to do, changes of the reason while waiting, and the return.
core::StorageFaultOptions PrintStorageFaults() {
  auto last = std::make_shared<std::string>();
  core::StorageFaultOptions so;  // every second, until the frame is stored or Ctrl-C
  so.on_status = [last, interval_s = so.retry_interval_ms / 1000.0](core::FaultEvent e,
                                                                    const core::StorageStatus& s) {
    ClearProgress();
    if (e == core::FaultEvent::kPaused) {
      std::printf("acquire: paused: %s\n", s.message.c_str());
      std::printf("acquire: waiting for session %s to take frames again (%s), retrying every %g s until it does "
                  "(Ctrl-C to stop; the frame just captured is kept in memory and the journal keeps every frame "
                  "before it)\n",
                  s.directory.c_str(), StorageRemedy(s.error), interval_s);
      *last = s.message;
    } else if (e == core::FaultEvent::kStillWaiting && s.message != *last) {
      std::printf("acquire: still waiting (%.0f s): %s\n", s.waited_s, s.message.c_str());
      *last = s.message;
    } else if (e == core::FaultEvent::kResumed) {
      std::printf("acquire: session %s takes frames again after %.1f s; continuing\n", s.directory.c_str(),
                  s.waited_s);
    }
    std::fflush(stdout);
  };
  return so;
}

// Writes one output file of the run (the tensor, the report): a write that fails names the
// option, the file and the error, says that nothing was left at the path and, with a session,
// that its frames are kept for a rerun.
void WriteOutput(const std::string& option, const std::string& session, const std::function<void()>& write) {
  try {
    write();
  } catch (const core::FileWriteError& e) {
    const bool storage = core::IsStorageError(e.error());
    std::string remedy = storage ? StorageRemedy(e.error()) : "fix that";
    // A library's own account of a full disk (HDF5's runs over several lines) says no more
    // than the error.
    const std::string what = storage ? e.path() + ": cannot write the file: " + std::strerror(e.error()) : e.what();
    if (session.empty())
      throw std::runtime_error(option + " " + what + "; nothing was written there and the acquisition is lost (" +
                               remedy + "; give --session DIR to keep a run's frames)");
    remedy[0] = char(std::toupper(static_cast<unsigned char>(remedy[0])));
    throw std::runtime_error(option + " " + what + "; nothing was written there. " + remedy +
                             ", then rerun the same command: it replays the frames of session " + session +
                             " and writes the file without capturing again");
  }
}

void RunAcquire(const AcquireArgs& args) {
  CheckWritable(args.tensor_out, "--tensor");
  CheckWritable(args.json_out, "--json");
  if (!args.calibration.empty()) CheckReadable(args.calibration, "--calibration");
  if (args.noise_sigma_given && args.noise_relative_given)
    throw std::runtime_error(
        "--noise-sigma and --noise-relative: give one, the noise's standard deviation in units of T "
        "(--noise-sigma S) or as a fraction of the brightest floodlit pixel (--noise-relative F)");
  if (args.test == "rms" && !args.rms_threshold_given)
    throw std::runtime_error("--test rms needs --rms-threshold T, the accepted RMS misfit in units of T");
  if (args.test == "rms" && !(args.rms_threshold > 0 && std::isfinite(args.rms_threshold))) {
    char value[32];
    std::snprintf(value, sizeof value, "%g", args.rms_threshold);
    throw std::runtime_error(std::string("--rms-threshold ") + value +
                             ": the RMS test needs a threshold > 0 (the accepted RMS misfit, in units of T)");
  }
  if (args.test != "rms" && args.rms_threshold_given)
    throw std::runtime_error("--rms-threshold applies to --test rms; the " + args.test +
                             " test accepts a misfit relative to the signal, set by --tolerance");
  if (!(args.symmetry_tolerance >= 0) || !std::isfinite(args.symmetry_tolerance)) {
    char value[32];
    std::snprintf(value, sizeof value, "%g", args.symmetry_tolerance);
    throw std::runtime_error(std::string("--symmetry-tolerance ") + value +
                             ": give a finite value >= 0, the largest accepted |T_ij - T_ji| relative to max |T|");
  }

  core::MethodOptions options;
  options.method = core::ParseMethod(args.method);
  const bool hierarchical =
      options.method == core::Method::kSymmetric || options.method == core::Method::kDual;
  if (!args.tensor_out.empty() && !hierarchical)
    throw std::runtime_error("--tensor: the " + args.method +
                             " method does not produce a hierarchical tensor (symmetric and dual do)");
  options.hierarchical.test.kind = args.test == "rms" ? core::Rank1TestKind::kRms : core::Rank1TestKind::kNoiseAware;
  options.hierarchical.test.tolerance = args.tolerance;
  options.hierarchical.test.rms_threshold = args.rms_threshold;
  options.hierarchical.max_levels = args.max_levels;
  options.hierarchical.max_patterns = args.max_patterns;
  options.hierarchical.threads = args.threads;
  core::HierarchicalTensor::SetRenderThreads(args.threads);
  options.hierarchical.guard = args.guard == "report" ? core::GuardAction::kReport
                               : args.guard == "stop" ? core::GuardAction::kStop
                                                      : core::GuardAction::kTighten;
  options.hierarchical.unlit_child = args.unlit_child == "always"        ? core::UnlitChild::kAlways
                                     : args.unlit_child == "when-needed" ? core::UnlitChild::kWhenNeeded
                                                                         : core::UnlitChild::kNever;
  options.lanczos.pattern_budget = args.budget;
  options.brute.measure = !args.count_only;
  core::ValidationOptions validation = ValidationFromArgs(args);
  if (options.method == core::Method::kBrute) validation.captures = 0;  // T is measured whole
  try {
    options.hierarchical.Check();
    options.lanczos.Check();
    if (args.validate < 0) validation.Check(0);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("bad option: ") + e.what());
  }

  // Lock the session before the devices are opened: a second process on it is refused at once,
  // not by a camera the first one holds.
  std::optional<core::SessionLock> session_lock;
  if (!args.session.empty()) {
    try {
      session_lock.emplace(args.session);
    } catch (const core::SessionInUse& e) {
      throw std::runtime_error(
          "session " + args.session + " is in use by " +
          (e.holder_pid() ? "process " + std::to_string(*e.holder_pid()) : std::string("another process")) +
          "; wait for it to finish or give another --session directory");
    }
  }

  std::unique_ptr<core::Measurement> device;
  std::unique_ptr<QGuiApplication> gui;  // for a projector window; outlives the rig
  hw::OpenedRig rig;
  std::unique_ptr<hw::DeviceRawRig> raw;  // a calibrated rig's devices
  std::unique_ptr<core::CalibratedMeasurement> calibrated;
  std::unique_ptr<core::FaultTolerantMeasurement> faults;
  bool window_projector = false;
  std::string source = args.scene.scene;
  std::string camera_noise;  // on a rig: how its camera's noise is known
  if (!args.rig.camera.empty()) {
    if (!args.scene.scene.empty())
      throw std::runtime_error("--scene and --camera: give one (a scene to simulate, or the camera of a rig)");
    if (args.noise_sigma != 0 || args.noise_relative != 0)
      throw std::runtime_error("--noise-sigma and --noise-relative apply to .npy scenes; a rig's noise is its camera's");
    hw::RigSetup setup = args.rig;
    if (!args.scene.size.empty()) {
      if (!args.calibration.empty())
        throw std::runtime_error("--size " + args.scene.size +
                                 ": with --calibration the ray space is the calibration's; leave out --size "
                                 "(the calibration sets the rays)");
      ParseSize(args.scene.size, &setup.width, &setup.height);
    }
    gui = GuiForProjector(setup);
    core::FaultToleranceOptions fo;
    fo.give_up_after_s = args.device_wait_s;
    fo.retry_configuration_faults = true;  // nobody presses Resume on a command line
    try {
      if (args.calibration.empty()) {
        if (!args.camera_noise.empty()) {
          const core::Calibration c = core::ReadCalibration(args.camera_noise);
          if (!c.noise.measured)
            throw std::runtime_error("--camera-noise " + args.camera_noise +
                                     ": holds no measurement of the camera's noise (made before the "
                                     "noise step, or its noise step did not pass): calibrate again");
          setup.noise = c.noise;
          setup.noise_file = args.camera_noise;
        }
        rig = hw::OpenRig(setup);
        camera_noise = rig.noise;
        std::printf("rig: %s; camera noise: %s\n", rig.label.c_str(), rig.noise.c_str());
        window_projector = rig.window_projector;
        faults = std::make_unique<core::FaultTolerantMeasurement>(*rig.rig, fo, PrintFaults(args, *rig.reconnect, fo));
      } else {
        // Read first: a bad file is refused before the devices are touched.
        core::Calibration c = core::ReadCalibration(args.calibration);
        if (!args.camera_noise.empty())
          throw std::runtime_error("--camera-noise with --calibration: the calibration holds the camera's "
                                   "noise; leave out --camera-noise");
        if (args.rig.noise_repeats > 0)
          throw std::runtime_error("--noise-from-repeats with --calibration: the calibration's noise step "
                                   "measures the camera's noise; leave out --noise-from-repeats");
        raw = hw::OpenRawRig(setup);
        camera_noise = c.noise.measured ? "measured (" + args.calibration + ")" : raw->noise();
        if (!c.noise.measured && raw->noise_nominal() && !args.rig.nominal_noise)
          throw std::runtime_error(
              "--calibration " + args.calibration +
              " holds no measurement of the camera's noise (made before the noise step, format "
              "version 1), and every test of the acquisition rests on it: calibrate again "
              "(symphoto-cli calibrate --camera " + setup.camera +
              " ...), or give --nominal-noise to use the nominal model (the acquisition may then "
              "be wrong without saying so)");
        calibrated = std::make_unique<core::CalibratedMeasurement>(*raw, std::move(c), args.calibration);
        std::printf("rig: %s, measured in the calibration's %dx%d rays (%s); camera noise: %s\n",
                    raw->label().c_str(), calibrated->width(), calibrated->height(), args.calibration.c_str(),
                    camera_noise.c_str());
        window_projector = raw->window_projector();
        faults = std::make_unique<core::FaultTolerantMeasurement>(*calibrated, fo,
                                                                  PrintFaults(args, raw->reconnector(), fo));
      }
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("cannot set up the rig: ") + e.what());
    }
    source = "rig:" + setup.camera + (setup.projector_screen.empty() ? "" : "@screen:" + setup.projector_screen);
  } else {
    if (args.scene.scene.empty())
      throw std::runtime_error("give --scene (a .npy file or a built-in scene) or --camera (the camera of a rig)");
    DenseNoise noise{args.noise_sigma, args.noise_relative, args.symmetrize, args.symmetry_tolerance};
    std::function<void(const std::string&)> log;  // the noise line; not with --quiet
    if (!args.quiet) log = [](const std::string& line) { std::printf("%s\n", line.c_str()); };
    auto factory = args.calibration.empty() ? MeasurementFactory(args.scene, noise, args.seed, log)
                                            : CalibratedMeasurementFactory(args.scene, args.calibration, args.seed);
    device = factory();
  }
  // A session journaled through one calibration is not resumed through another.
  if (!args.calibration.empty()) source += " calibration:" + args.calibration;
  core::Measurement* measurement = faults ? static_cast<core::Measurement*>(faults.get()) : device.get();
  const int width = measurement->width(), height = measurement->height(), channels = measurement->channels();
  try {
    validation.Check(int64_t(width) * height);
  } catch (const std::invalid_argument& e) {
    // The message names its field: captures (--validate) or classes (--validate-classes).
    const std::string what = e.what();
    const bool classes = what.rfind("classes", 0) == 0;
    throw std::runtime_error((classes ? "--validate-classes: " : "--validate: ") + what);
  }
  std::unique_ptr<core::PacedMeasurement> paced;
  if (args.pace > 0) {
    paced = std::make_unique<core::PacedMeasurement>(*measurement, args.pace);
    measurement = paced.get();
  }
  std::unique_ptr<core::JournaledMeasurement> journal;
  if (!args.session.empty()) {
    char setup[512];
    std::snprintf(setup, sizeof setup,
                  "method=%s test=%s tolerance=%.12g rms=%.12g max_levels=%d max_patterns=%lld budget=%lld count_only=%d "
                  "noise_sigma=%.12g noise_relative=%.12g validate=%d validate_classes=%s",
                  args.method.c_str(), args.test.c_str(), args.tolerance, args.rms_threshold, args.max_levels,
                  static_cast<long long>(args.max_patterns),
                  static_cast<long long>(args.budget), args.count_only ? 1 : 0, args.noise_sigma, args.noise_relative,
                  validation.captures, args.validate_classes.c_str());
    // Only when not the default, so that sessions begun before the guard existed still resume.
    const std::string session_setup =
        std::string(setup) + (args.guard != "tighten" ? " guard=" + args.guard : "") +
        (args.unlit_child != "never" ? " unlit_child=" + args.unlit_child : "");
    core::JournalIdentity id{source, session_setup, width, height, channels, args.seed};
    try {
      journal = std::make_unique<core::JournaledMeasurement>(*measurement, std::move(*session_lock), id);
    } catch (const core::SessionMismatch& e) {
      throw std::runtime_error(MismatchMessage(e));
    }
    // The virtual lab's first capture carries its black-level frames, and so does a calibrated
    // measurement's: a resumed run counts them once, as the run that started the session did.
    const core::Measurement* clocked = calibrated ? calibrated.get() : device.get();
    if (clocked)
      if (auto clock = core::CaptureClock(*clocked)) journal->set_capture_clock(std::move(clock));
    // A full disk or an unwritable directory pauses the acquisition as a lost device does.
    journal->WaitOnStorageFaults(PrintStorageFaults());
    measurement = journal.get();
    if (!args.quiet) {
      if (journal->frames_on_disk() > 0)
        std::printf("session %s: resuming; %lld captured frames on disk will be replayed\n", args.session.c_str(),
                    static_cast<long long>(journal->frames_on_disk()));
      else
        std::printf("session %s: new; every capture is journaled\n", args.session.c_str());
    }
  }
  // On top of the journal, so that the capture in progress is journaled before the stop.
  StopOnSignal stop_on_signal(*measurement);
  measurement = &stop_on_signal;

  // The run controller takes the method's captures, then the validation's (after them: fresh
  // noise, journaled in order), and reports each level and each pattern on its thread.
  core::RunOptions run_options;
  run_options.method = options;
  run_options.validation = validation;
  run_options.keep_validation_samples = false;
  ProgressLine progress(!args.quiet, args.progress_every_s);
  core::RunCallbacks callbacks;
  if (!args.quiet) {
    callbacks.on_level = [&progress](const core::LevelStats& l) { progress.Print(core::LevelLine(l)); };
    callbacks.on_progress = [&progress](const core::RunProgress& p) { progress.Show(p); };
  }
  std::shared_ptr<const core::RunOutcome> outcome;
  auto acquire = [&] {
    struct Shown {
      explicit Shown(ProgressLine* p) { g_progress = p; }
      ~Shown() {
        g_progress = nullptr;
        ClearProgress();
      }
    } shown(&progress);
    core::RunController controller(*measurement, run_options, callbacks);
    controller.Start();
    outcome = controller.Wait();
    if (outcome->exception) std::rethrow_exception(outcome->exception);
  };
  // Ctrl-C and SIGTERM stop at the next capture boundary, until the files are written (so a
  // signal never leaves a partial file); the previous handlers come back at the end.
  StopSignals stop_signals;
  {
    std::vector<std::function<void()>> cancels;
    if (faults) cancels.push_back([f = faults.get()] { f->Cancel(); });
    if (journal) cancels.push_back([j = journal.get()] { j->Cancel(); });
    CancelWaitOnSignal cancel_wait(std::move(cancels));
    try {
      if (window_projector)  // the projector's window lives on this thread: keep it answering
        hw::RunOffGuiThread(acquire);
      else
        acquire();
    } catch (const core::AcquisitionCancelled&) {
      StopSignals::ThrowIfReceived();  // the signal ended a wait for a device
      throw;
    }
  }
  StopSignals::ThrowIfReceived();  // came after the last capture: still a stop
  const core::MethodRun& run = outcome->run;
  const core::ValidationReport& report = outcome->validation;
  if (!outcome->validation_error.empty())
    std::fprintf(stderr, "warning: --validate: %s; the acquisition's result is kept, without a validation\n",
                 outcome->validation_error.c_str());
  const core::AcquisitionResult& result = run.result;
  std::printf("%dx%d rays, %s: %s\n", width, height, args.method.c_str(),
              core::SummaryLine(result).c_str());
  if (result.suspect) std::printf("SUSPECT TENSOR: %s\n", result.suspect_reason.c_str());
  if (report.captures > 0) std::printf("%s\n", core::ValidationLines(report).c_str());
  if (rig.rig && args.rig.noise_repeats >= 2) {
    // What the repeats measured, against the model the merge weighed with.
    const hw::RigStats& st = rig.rig->stats();
    if (st.repeat_model_variance > 0) {
      const double ratio = st.repeat_measured_variance / st.repeat_model_variance;
      char line[160];
      std::snprintf(line, sizeof line, "%.3gx the variance of the merge's model", ratio);
      camera_noise += std::string("; measured ") + line;
      std::printf("camera noise: measured from %d repeats of each capture, %s\n", args.rig.noise_repeats, line);
    }
  }
  if (journal)
    std::printf("session %s: %lld frames replayed from disk, %lld captured\n", args.session.c_str(),
                static_cast<long long>(journal->replayed()), static_cast<long long>(journal->captured()));
  if (journal && journal->recaptured_from() >= 0)
    std::fprintf(stderr, "warning: session %s: %s; it and the frames after it were captured again\n",
                 args.session.c_str(), journal->damaged_frame().c_str());

  if (!args.tensor_out.empty())
    WriteOutput("--tensor", args.session, [&] {
      core::WriteTensorFile(args.tensor_out, *result.tensor,
                            core::SuspectReason(result, report.captures > 0 ? &report : nullptr));
    });
  if (!args.json_out.empty()) {
    core::AcquisitionSetup setup{source,           args.method,         args.tolerance,
                                 args.noise_sigma, args.noise_relative, args.seed,
                                 camera_noise,     args.unlit_child};
    const std::string json = core::AcquisitionReportJson(setup, width, height, channels, result,
                                                         report.captures > 0 ? &report : nullptr);
    WriteOutput("--json", args.session,
                [&] { core::WriteFileAtomically(args.json_out, json.data(), json.size()); });
  }
}

}  // namespace

void AddAcquireCommand(CLI::App& app) {
  auto args = std::make_shared<AcquireArgs>();
  CLI::App* cmd = app.add_subcommand(
      "acquire", "Acquire the light transport of a scene hierarchically and report patterns, time and error");
  cmd->add_option("--scene", args->scene.scene,
                  "Scene: a .npy file (float32/float64, shape (n, n) or (n, n, 3), n = W*H, ray y*W + x) "
                  "or a built-in virtual-lab scene (see `symphoto-cli scenes`); or --camera");
  cmd->add_option("--width", args->scene.width, "Ray image width W (for .npy scenes)")->check(kPositive);
  cmd->add_option("--height", args->scene.height, "Ray image height H (for .npy scenes)")->check(kPositive);
  cmd->add_option("--size", args->scene.size,
                  "Ray image size WxH (instead of --width and --height); built-in scenes default to 128x128");
  AddChannelsOption(cmd, &args->scene.channels);
  cmd->add_option("--method", args->method,
                  "symmetric (rank-1 and empty leaves), dual (dual photography: empty leaves only), "
                  "brute (one pattern per ray) or lanczos (Krylov, optical products)")
      ->check(CLI::IsMember({"symmetric", "dual", "brute", "lanczos"}))
      ->capture_default_str();
  cmd->add_option("--budget", args->budget,
                  "Lanczos: pattern budget (captures, signed vectors cost two; at most n, brute "
                  "force's count)")
      ->capture_default_str();
  cmd->add_flag("--count-only", args->count_only,
                "Brute force: count the n patterns and time one capture instead of measuring all");
  cmd->add_option("--test", args->test, "Rank-1 test: noise-aware, or rms (the paper's absolute RMS threshold)")
      ->check(CLI::IsMember({"noise-aware", "rms"}))
      ->capture_default_str();
  AddToleranceOption(cmd, &args->tolerance);
  cmd->add_option("--rms-threshold", args->rms_threshold, "RMS test (needed with --test rms, refused otherwise): accepted RMS misfit, in units of T")
      ->capture_default_str();
  cmd->add_option("--noise-sigma", args->noise_sigma,
                  ".npy scenes: Gaussian measurement noise added to every capture (standard deviation, "
                  "units of T; or --noise-relative, not both); the engine is told. Built-in scenes use the "
                  "virtual camera's noise model")
      ->capture_default_str();
  AddNoiseRelativeOption(cmd, &args->noise_relative);
  AddNoiseSeedOption(cmd, &args->seed);
  cmd->add_flag("--symmetrize", args->symmetrize, "Accept a non-symmetric matrix by using (T + T^T) / 2");
  cmd->add_option("--symmetry-tolerance", args->symmetry_tolerance,
                  "Largest accepted |T_ij - T_ji| relative to max |T| (>= 0)")
      ->capture_default_str();
  cmd->add_option("--max-levels", args->max_levels, "Stop after this many levels (-1: until resolved)")
      ->capture_default_str();
  cmd->add_option("--guard", args->guard,
                  "What the engine does when its guard finds the claimed noise too large (the floodlit image "
                  "varies from pixel to pixel less than that noise would, or a diagonal block of 64 rays or "
                  "more passed as rank 1 or empty within it although the floodlit image over it has real "
                  "structure): report (mark the tensor suspect), tighten (mark it, scale every variance down "
                  "to what the floodlit image allows and measure such blocks further) or stop (mark it and "
                  "stop after the level)")
      ->check(CLI::IsMember({"report", "tighten", "stop"}))
      ->capture_default_str();
  cmd->add_option(
         "--unlit-child", args->unlit_child,
         "Symmetric and dual: which levels leave one child of every block they measure unlit, its "
         "image derived as its block's image less its lit siblings' (carrying all their noise): "
         "never (every child lit, as the paper), when-needed (only a level that would otherwise "
         "cost more patterns than it can save, so that no acquisition takes more than the n "
         "patterns of brute force) or always (the fewest patterns where the extra noise is "
         "affordable)")
      ->check(CLI::IsMember({"never", "when-needed", "always"}))
      ->capture_default_str();
  AddMaxPatternsOption(cmd, &args->max_patterns);
  AddThreadsOption(cmd, &args->threads);
  cmd->add_option("--tensor", args->tensor_out, "Write the hierarchical tensor (HDF5) to this file");
  cmd->add_option("--json", args->json_out, "Write the report (JSON: totals and one object per level)");
  cmd->add_option("--session", args->session,
                  "Journal every capture (EXR) into this directory; if it holds an interrupted session "
                  "with the same scene and options, replay its frames and continue. One process at a time; "
                  "Ctrl-C stops after the capture in progress and the same command resumes; a full or "
                  "unwritable disk pauses the run until the directory takes frames again");
  cmd->add_option("--pace", args->pace,
                  "Sleep after each capture for its simulated time times this factor (0: full speed)")
      ->check(kNonNegative);
  cmd->add_option("--calibration", args->calibration,
                  "Measure in the ray space of this calibration file (symphoto-cli calibrate): on the rig of "
                  "--camera, or with --scene lightfield-3x3 on the virtual lab's mirror-array rig; refused "
                  "when made for other devices or another resolution");
  cmd->add_option("--validate", args->validate,
                  "After the acquisition, capture K validation patterns it never used (points, lines, edges, "
                  "block mosaics, smooth light), predict them from the result and report the estimated error "
                  "with an interval and its noise floor, and repeat the brightest one to check the camera's "
                  "noise (a repeat off by more than 2x in deviation marks the tensor suspect); works on a rig "
                  "(0: none; not for brute force)")
      ->capture_default_str();
  cmd->add_option("--validate-classes", args->validate_classes,
                  "Comma-separated classes the validation patterns are drawn from, in turn: point, line, "
                  "edge, block2, block4, block8, block16, smooth")
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "Print only the summary and validation lines (and, on devices, the rig line)");
  cmd->add_option("--progress-every", args->progress_every_s,
                  "When the output is not a terminal, print a 'progress:' line (level, pattern of the level's count, "
                  "time left in the level) at most every S seconds (0: after every pattern); on a terminal the line "
                  "is live")
      ->check(kNonNegative)
      ->capture_default_str();
  AddRigOptions(cmd, &args->rig,
                "Acquire on a rig instead of --scene (with --calibration: in its ray space); --size WxH "
                "sets the rays of an uncalibrated rig (default: the projector's size)");
  cmd->add_option("--camera-noise", args->camera_noise,
                  "Rig without --calibration: the calibration file (symphoto-cli calibrate --camera) whose "
                  "measured camera noise the rig uses; it must be this camera's, at this pixel format's bits");
  cmd->add_flag("--nominal-noise", args->rig.nominal_noise,
                "Rig: use the nominal noise model (a 12-bit sensor's, rescaled to the pixel format's bits) for "
                "a camera whose noise is not measured; without it such a rig is refused, since the "
                "acquisition's tests rest on the noise and may then be wrong without saying so. Simulated "
                "cameras (virtual:) and screen grabs know their noise");
  cmd->add_option("--noise-from-repeats", args->rig.noise_repeats,
                  "Rig without --calibration: measure the camera's noise on every capture instead, from N "
                  "repeats of each pattern's HDR image (their mean is the capture, their spread its variance; "
                  "N times the exposures), for a camera whose noise is not measured; the report says how far "
                  "the model is off")
      ->check(CLI::Range(2, 64));
  cmd->add_option("--device-wait", args->device_wait_s,
                  "Rig: when a device goes away (camera unplugged, frame timeout, screen gone, wrong pixel "
                  "format), wait this long for it, seconds, retrying every second, then stop (-1: wait forever)")
      ->capture_default_str();
  cmd->callback([args, cmd] {
    args->rms_threshold_given = cmd->count("--rms-threshold") > 0;
    args->noise_sigma_given = cmd->count("--noise-sigma") > 0;
    args->noise_relative_given = cmd->count("--noise-relative") > 0;
    try {
      RunAcquire(*args);
    } catch (const Interrupted& e) {
      // Everything of the run is gone by now (the journal closed, the devices released).
      std::fflush(stdout);
      std::fprintf(stderr, "acquire: interrupted; %s\n",
                   args->session.empty() ? "nothing was written (give --session DIR to make a run resumable)"
                                         : "rerun the same command to resume");
      std::fflush(stderr);
      std::exit(128 + e.signal_number());  // 130 for SIGINT, 143 for SIGTERM, as a shell reports
    }
  });
}

}  // namespace sp::app
