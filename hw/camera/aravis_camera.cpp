// The Aravis backend: the only file of the project that includes <arv.h> (GLib's headers clash
// with Qt's `signals` macro, so nothing here may include Qt).

#include "hw/camera/aravis_camera.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "hw/camera/raw_conversion.h"
#include "core/base/format.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wcast-align"
#include <arv.h>
#pragma GCC diagnostic pop

namespace sp::hw {

namespace {

// PFNC codes of the formats hw converts (the numbers Aravis reports for a buffer).
struct PfncCode {
  uint32_t code;
  PixelFormat format;
};

constexpr std::array<PfncCode, 27> kPfnc{{
    {0x01080001u, PixelFormat::kMono8},     {0x01100003u, PixelFormat::kMono10},
    {0x01100005u, PixelFormat::kMono12},    {0x010C0006u, PixelFormat::kMono12Packed},
    {0x010C0047u, PixelFormat::kMono12p},   {0x01100025u, PixelFormat::kMono14},
    {0x01100007u, PixelFormat::kMono16},    {0x01080009u, PixelFormat::kBayerRG8},
    {0x01080008u, PixelFormat::kBayerGR8},  {0x0108000Au, PixelFormat::kBayerGB8},
    {0x0108000Bu, PixelFormat::kBayerBG8},  {0x0110000Du, PixelFormat::kBayerRG10},
    {0x0110000Cu, PixelFormat::kBayerGR10}, {0x0110000Eu, PixelFormat::kBayerGB10},
    {0x0110000Fu, PixelFormat::kBayerBG10}, {0x01100011u, PixelFormat::kBayerRG12},
    {0x01100010u, PixelFormat::kBayerGR12}, {0x01100012u, PixelFormat::kBayerGB12},
    {0x01100013u, PixelFormat::kBayerBG12}, {0x0110002Fu, PixelFormat::kBayerRG16},
    {0x0110002Eu, PixelFormat::kBayerGR16}, {0x01100030u, PixelFormat::kBayerGB16},
    {0x01100031u, PixelFormat::kBayerBG16}, {0x02180014u, PixelFormat::kRGB8},
    {0x02180015u, PixelFormat::kBGR8},      {0x0230001Au, PixelFormat::kRGB12},
    {0x02300033u, PixelFormat::kRGB16},
}};

PixelFormat FromPfnc(uint32_t code) {
  for (const PfncCode& p : kPfnc)
    if (p.code == code) return p.format;
  return PixelFormat::kUnknown;
}

// A device's enumeration entry for a pixel format; older GigE cameras say "RGB8Packed".
PixelFormat FromDeviceName(const std::string& name) {
  const PixelFormat f = ParsePixelFormat(name);
  if (f != PixelFormat::kUnknown) return f;
  if (name == "RGB8Packed") return PixelFormat::kRGB8;
  if (name == "BGR8Packed") return PixelFormat::kBGR8;
  if (name == "RGB12Packed") return PixelFormat::kRGB12;
  return PixelFormat::kUnknown;
}

std::string BackendOf(const std::string& protocol) {
  if (protocol == "GigEVision") return "aravis-gige";
  if (protocol == "USB3Vision") return "aravis-usb3";
  if (protocol == "Fake") return "aravis-fake";
  return "aravis";
}

std::string Str(const char* s) { return s ? std::string(s) : std::string(); }

// Aravis' device list is global: its discovery (arv_update_device_list, which arv_camera_new
// also runs) must not run on two threads at once, as the devices panel's scan and a live
// preview's reconnection would otherwise do.
std::mutex& DiscoveryMutex() {
  static std::mutex m;
  return m;
}

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// GLib's owned error, freed on scope exit.
struct Error {
  GError* e = nullptr;
  ~Error() { g_clear_error(&e); }
  GError** out() {
    g_clear_error(&e);
    return &e;
  }
  explicit operator bool() const { return e != nullptr; }
  std::string message() const { return e && e->message ? e->message : "unknown error"; }
  // The device did not answer (as opposed to refusing a value).
  bool unresponsive() const {
    return e && e->domain == arv_device_error_quark() &&
           (e->code == ARV_DEVICE_ERROR_TIMEOUT || e->code == ARV_DEVICE_ERROR_NOT_CONNECTED ||
            e->code == ARV_DEVICE_ERROR_TRANSFER_ERROR);
  }
};

// GObject's type-check macros are C casts; keep them in one place.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
ArvGcFeatureNode* AsFeatureNode(ArvGcNode* node) {
  return (node && ARV_IS_GC_FEATURE_NODE(node)) ? ARV_GC_FEATURE_NODE(node) : nullptr;
}
#pragma GCC diagnostic pop

constexpr int kSnapBuffers = 4;
constexpr int kStreamBuffers = 8;
constexpr int kMaxIncompleteFrames = 3;

}  // namespace

struct AravisCamera::Impl {
  enum class Mode { kIdle, kTriggered, kFreeRun, kStreaming };

  std::string id;
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  gulong lost_handler = 0;
  std::atomic<bool> lost{false};
  std::atomic<bool> unresponsive{false};
  CameraInfo info;
  CameraCapabilities caps;
  std::vector<std::pair<PixelFormat, std::string>> device_formats;
  Mode mode = Mode::kIdle;
  std::atomic<double> exposure_us{0};
  std::atomic<double> gain{0};
  const std::atomic<bool>* demosaic = nullptr;

  FrameStream frames;
  std::thread pull;
  std::atomic<bool> stop_pull{false};

  static void OnControlLost(ArvDevice*, gpointer data) { static_cast<Impl*>(data)->lost = true; }

  std::string Name() const { return "camera '" + id + "'"; }

  [[noreturn]] void Fail(const std::string& what, const Error& error) {
    if (error.unresponsive()) {
      unresponsive = true;
      throw DeviceError(
          core::FaultKind::kDisconnected, Name(),
          Name() + " stopped responding (" + what + ": " + error.message() +
              "). Check its cable, network and power, then reopen it and hand the new "
              "camera to the rig.");
    }
    throw DeviceError(core::FaultKind::kConfiguration, Name(),
                      Name() + ": " + what + " failed: " + error.message() +
                          ". Check the camera's settings (arv-tool-0.8 shows its features).");
  }

  void CheckAlive() const {
    if (lost)
      throw DeviceError(core::FaultKind::kDisconnected, Name(),
                        Name() +
                            " was disconnected (Aravis lost control of it). Check its cable and "
                            "power, reopen it and hand the new camera to the rig.");
  }

  void Open() {
    Error e;
    {
      std::lock_guard<std::mutex> lock(DiscoveryMutex());
      arv_update_device_list();
      camera = arv_camera_new(id.c_str(), e.out());
    }
    if (!camera)
      throw DeviceError(core::FaultKind::kDisconnected, Name(),
                        Name() + " could not be opened through Aravis: " + e.message() +
                            ". Check that it is connected and not controlled by another program.");
    ArvDevice* device = arv_camera_get_device(camera);
    lost_handler = g_signal_connect_data(device, "control-lost",
                                         reinterpret_cast<GCallback>(&Impl::OnControlLost), this,
                                         nullptr, GConnectFlags(0));
    info.id = id;
    info.vendor = Str(arv_camera_get_vendor_name(camera, e.out()));
    info.model = Str(arv_camera_get_model_name(camera, e.out()));
    info.serial = Str(arv_camera_get_device_serial_number(camera, e.out()));
    if (arv_camera_is_gv_device(camera))
      info.backend = "aravis-gige";
    else if (arv_camera_is_uv_device(camera))
      info.backend = "aravis-usb3";
    else
      info.backend = "aravis-fake";
    ReadCapabilities();
  }

  void ReadCapabilities() {
    Error e;
    caps = CameraCapabilities();
    ReadRegion();
    caps.has_exposure = arv_camera_is_exposure_time_available(camera, e.out());
    if (caps.has_exposure) {
      arv_camera_get_exposure_time_bounds(camera, &caps.exposure_min_us, &caps.exposure_max_us,
                                          e.out());
      if (e) Fail("reading the exposure range", e);
      exposure_us = arv_camera_get_exposure_time(camera, e.out());
      if (e) Fail("reading the exposure time", e);
    }
    caps.has_gain = arv_camera_is_gain_available(camera, e.out());
    if (caps.has_gain) {
      arv_camera_get_gain_bounds(camera, &caps.gain_min, &caps.gain_max, e.out());
      if (e) Fail("reading the gain range", e);
      gain = arv_camera_get_gain(camera, e.out());
      if (e) Fail("reading the gain", e);
    }
    caps.has_frame_rate = arv_camera_is_frame_rate_available(camera, e.out());
    if (e) {
      caps.has_frame_rate = false;  // a device without the feature may say so by an error
      (void)e.out();                // clears it
    }
    if (caps.has_frame_rate) {
      arv_camera_get_frame_rate_bounds(camera, &caps.frame_rate_min, &caps.frame_rate_max,
                                       e.out());
      if (e) Fail("reading the frame rate range", e);
    }
    guint n = 0;
    const char** names = arv_camera_dup_available_pixel_formats_as_strings(camera, &n, e.out());
    if (e) Fail("listing the pixel formats", e);
    device_formats.clear();
    for (guint i = 0; i < n; ++i) {
      const PixelFormat f = FromDeviceName(Str(names[i]));
      if (f != PixelFormat::kUnknown) {
        device_formats.emplace_back(f, Str(names[i]));
        caps.pixel_formats.push_back(f);
      }
    }
    g_free(static_cast<gpointer>(names));
    // Aravis' in-process fake accepts TriggerMode but ignores it: frames keep coming.
    caps.software_trigger =
        info.backend != "aravis-fake" && arv_camera_is_software_trigger_supported(camera, e.out());
    caps.simulated = false;
  }

  void ReadRegion() {
    Error e;
    gint x = 0, y = 0, w = 0, h = 0;
    arv_camera_get_region(camera, &x, &y, &w, &h, e.out());
    if (e) Fail("reading the region of interest", e);
    caps.width = w;
    caps.height = h;
  }

  void DestroyStream() {
    if (stream) {
      g_object_unref(stream);
      stream = nullptr;
    }
  }

  // Stops the acquisition without raising: used on the way to another mode and on failures.
  // A device that is gone or not answering is not asked (each request would wait 2.5 s).
  void StopAcquisitionQuietly() {
    if (mode != Mode::kIdle && !lost && !unresponsive) {
      Error e;
      arv_camera_stop_acquisition(camera, e.out());
    }
    mode = Mode::kIdle;
    DestroyStream();
  }

  void EnsureAcquisition(Mode wanted) {
    if (mode == wanted && stream) return;
    StopAcquisitionQuietly();
    Error e;
    arv_camera_set_acquisition_mode(camera, ARV_ACQUISITION_MODE_CONTINUOUS, e.out());
    if (e) Fail("setting continuous acquisition", e);
    if (wanted == Mode::kTriggered) {
      arv_camera_set_trigger(camera, "Software", e.out());
      if (e) Fail("setting the software trigger", e);
    } else {
      arv_camera_clear_triggers(camera, e.out());
      if (e && e.unresponsive()) Fail("switching the triggers off", e);  // else: has none
    }
    stream = arv_camera_create_stream(camera, nullptr, nullptr, e.out());
    if (!stream) Fail("creating the stream", e);
    const guint payload = arv_camera_get_payload(camera, e.out());
    if (e) Fail("reading the payload size", e);
    const int buffers = wanted == Mode::kStreaming ? kStreamBuffers : kSnapBuffers;
    for (int i = 0; i < buffers; ++i)
      arv_stream_push_buffer(stream, arv_buffer_new_allocate(payload));
    arv_camera_start_acquisition(camera, e.out());
    if (e) {
      DestroyStream();
      Fail("starting the acquisition", e);
    }
    mode = wanted;
  }

  // Returns frames waiting in the output queue to the input queue.
  void Flush() {
    while (ArvBuffer* b = arv_stream_try_pop_buffer(stream)) arv_stream_push_buffer(stream, b);
  }

  Frame ToFrame(ArvBuffer* b) const {
    size_t size = 0;
    const void* data = arv_buffer_get_image_data(b, &size);
    const uint32_t code = uint32_t(arv_buffer_get_image_pixel_format(b));
    RawImage raw;
    raw.data = data;
    raw.size = size;
    raw.width = arv_buffer_get_image_width(b);
    raw.height = arv_buffer_get_image_height(b);
    raw.format = FromPfnc(code);
    if (raw.format == PixelFormat::kUnknown) {
      char hex[16];
      std::snprintf(hex, sizeof hex, "0x%08x", code);
      throw DeviceError(
          core::FaultKind::kConfiguration, Name(),
          Name() + " delivered a frame in pixel format " + hex +
              ", which hw does not convert. Set one of: " + SupportedPixelFormatNames() + ".");
    }
    gint xpad = 0, ypad = 0;
    arv_buffer_get_image_padding(b, &xpad, &ypad);
    raw.row_bytes = PixelFormatRowBytes(raw.format, raw.width) + size_t(std::max(xpad, 0));
    Frame f;
    try {
      f = ConvertRaw(raw, demosaic ? demosaic->load() : true);
    } catch (const std::invalid_argument& error) {
      throw DeviceError(core::FaultKind::kTimeout, Name(),
                        Name() + " delivered a malformed frame: " + error.what() + ".");
    }
    f.exposure_us = exposure_us;
    f.gain = gain;
    f.sequence = arv_buffer_get_frame_id(b);
    f.received_s = NowSeconds();
    return f;
  }

  [[noreturn]] void NoFrame(int timeout_ms, bool triggered) {
    CheckAlive();
    // Tell a camera that is gone from one that answers but did not deliver.
    Error e;
    arv_camera_get_exposure_time(camera, e.out());
    if (e && e.unresponsive())
      Fail("no frame within " + std::to_string(timeout_ms) + " ms, and reading a register", e);
    throw DeviceError(
        core::FaultKind::kTimeout, Name(),
        Name() + " delivered no frame within " + std::to_string(timeout_ms) + " ms" +
            (triggered ? " of a software trigger" : "") + ", although it answers. " +
            (triggered ? "Check that TriggerSource is Software and nothing else holds "
                         "the trigger, or raise the frame timeout."
                       : "Check its frame rate, or raise the frame timeout."));
  }

  Frame Snap(int timeout_ms) {
    if (timeout_ms <= 0)
      throw std::invalid_argument("Snap: timeout_ms must be > 0, got " +
                                  std::to_string(timeout_ms));
    if (mode == Mode::kStreaming)
      throw std::logic_error(Name() + " is streaming; call StopStream() before Snap()");
    CheckAlive();
    const bool triggered = caps.software_trigger;
    EnsureAcquisition(triggered ? Mode::kTriggered : Mode::kFreeRun);
    const guint64 wait_us =
        guint64(timeout_ms) * 1000u + guint64(std::max(0.0, double(exposure_us)));
    Flush();
    Error e;
    if (!triggered) {
      // The frame being exposed during this call may mix old settings: drop it.
      ArvBuffer* first = arv_stream_timeout_pop_buffer(stream, wait_us);
      if (!first) NoFrame(timeout_ms, false);
      arv_stream_push_buffer(stream, first);
    }
    for (int attempt = 1;; ++attempt) {
      if (triggered) {
        arv_camera_software_trigger(camera, e.out());
        if (e) Fail("the software trigger", e);
      }
      ArvBuffer* b = arv_stream_timeout_pop_buffer(stream, wait_us);
      if (!b) NoFrame(timeout_ms, triggered);
      const ArvBufferStatus status = arv_buffer_get_status(b);
      if (status == ARV_BUFFER_STATUS_SUCCESS) {
        struct Requeue {
          ArvStream* s;
          ArvBuffer* b;
          ~Requeue() { arv_stream_push_buffer(s, b); }
        } requeue{stream, b};
        unresponsive = false;  // it answered: stopping it later is worth a request again
        return ToFrame(b);
      }
      arv_stream_push_buffer(stream, b);
      CheckAlive();
      if (attempt >= kMaxIncompleteFrames)
        throw DeviceError(core::FaultKind::kTimeout, Name(),
                          Name() + " delivered " + std::to_string(attempt) +
                              " incomplete frames in a row (buffer status " +
                              std::to_string(int(status)) +
                              "). Check the network (packet size, jumbo frames, bandwidth).");
    }
  }

  void StartStream(FrameCallback callback, const std::atomic<bool>* demosaic_flag) {
    if (mode == Mode::kStreaming) throw std::logic_error(Name() + " is already streaming");
    CheckAlive();
    demosaic = demosaic_flag;
    EnsureAcquisition(Mode::kStreaming);
    const uint64_t gen = frames.Start(std::move(callback));
    stop_pull = false;
    pull = std::thread([this, gen] {
      while (!stop_pull) {
        ArvBuffer* b = arv_stream_timeout_pop_buffer(stream, 100000);
        if (!b) {
          if (lost) break;
          continue;
        }
        if (arv_buffer_get_status(b) == ARV_BUFFER_STATUS_SUCCESS) {
          try {
            frames.Offer(ToFrame(b), gen);
          } catch (const DeviceError&) {
            // A frame the backend cannot convert is not shown; the next one may be fine.
          }
        }
        arv_stream_push_buffer(stream, b);
      }
    });
  }

  void StopStream() {
    if (mode != Mode::kStreaming) return;
    stop_pull = true;
    if (pull.joinable()) pull.join();
    frames.Stop();
    StopAcquisitionQuietly();
  }

  ~Impl() {
    StopStream();
    StopAcquisitionQuietly();
    if (camera) {
      if (lost_handler) g_signal_handler_disconnect(arv_camera_get_device(camera), lost_handler);
      g_object_unref(camera);
    }
  }
};

AravisCamera::AravisCamera(const std::string& id) : impl_(std::make_unique<Impl>()) {
  impl_->id = id;
  impl_->demosaic = &demosaic_;
  impl_->Open();
}

AravisCamera::~AravisCamera() = default;

CameraInfo AravisCamera::info() const { return impl_->info; }

CameraCapabilities AravisCamera::capabilities() const { return impl_->caps; }

double AravisCamera::exposure_us() const {
  impl_->CheckAlive();
  if (!impl_->caps.has_exposure) return 0;
  Error e;
  const double v = arv_camera_get_exposure_time(impl_->camera, e.out());
  if (e) impl_->Fail("reading the exposure time", e);
  return v;
}

double AravisCamera::set_exposure_us(double exposure_us) {
  const CameraCapabilities& c = impl_->caps;
  if (!c.has_exposure) throw std::invalid_argument(impl_->Name() + " has no exposure control");
  if (!std::isfinite(exposure_us) || exposure_us < c.exposure_min_us ||
      exposure_us > c.exposure_max_us)
    throw std::invalid_argument("exposure_us " + core::ShortNumber(exposure_us) + " is outside " + impl_->Name() +
                                "'s range " + core::ShortNumber(c.exposure_min_us) + " .. " +
                                core::ShortNumber(c.exposure_max_us) + " us");
  impl_->CheckAlive();
  Error e;
  arv_camera_set_exposure_time(impl_->camera, exposure_us, e.out());
  if (e) impl_->Fail("setting the exposure time", e);
  const double applied = arv_camera_get_exposure_time(impl_->camera, e.out());
  if (e) impl_->Fail("reading the exposure time", e);
  impl_->exposure_us = applied;
  return applied;
}

double AravisCamera::gain() const {
  impl_->CheckAlive();
  if (!impl_->caps.has_gain) return 0;
  Error e;
  const double v = arv_camera_get_gain(impl_->camera, e.out());
  if (e) impl_->Fail("reading the gain", e);
  return v;
}

double AravisCamera::set_gain(double gain) {
  const CameraCapabilities& c = impl_->caps;
  if (!c.has_gain) throw std::invalid_argument(impl_->Name() + " has no gain control");
  if (!std::isfinite(gain) || gain < c.gain_min || gain > c.gain_max)
    throw std::invalid_argument("gain " + core::ShortNumber(gain) + " is outside " + impl_->Name() + "'s range " +
                                core::ShortNumber(c.gain_min) + " .. " + core::ShortNumber(c.gain_max));
  impl_->CheckAlive();
  Error e;
  arv_camera_set_gain(impl_->camera, gain, e.out());
  if (e) impl_->Fail("setting the gain", e);
  const double applied = arv_camera_get_gain(impl_->camera, e.out());
  if (e) impl_->Fail("reading the gain", e);
  impl_->gain = applied;
  return applied;
}

double AravisCamera::frame_rate() const {
  impl_->CheckAlive();
  if (!impl_->caps.has_frame_rate) return 0;
  Error e;
  const double v = arv_camera_get_frame_rate(impl_->camera, e.out());
  if (e) impl_->Fail("reading the frame rate", e);
  return v;
}

double AravisCamera::set_frame_rate(double frames_per_s) {
  const CameraCapabilities& c = impl_->caps;
  if (!c.has_frame_rate)
    throw std::invalid_argument(impl_->Name() + " has no frame rate control");
  if (!std::isfinite(frames_per_s) || frames_per_s < c.frame_rate_min ||
      frames_per_s > c.frame_rate_max)
    throw std::invalid_argument("frame rate " + core::ShortNumber(frames_per_s) + " is outside " +
                                impl_->Name() + "'s range " + core::ShortNumber(c.frame_rate_min) +
                                " .. " + core::ShortNumber(c.frame_rate_max) + " frames/s");
  impl_->CheckAlive();
  Error e;
  arv_camera_set_frame_rate(impl_->camera, frames_per_s, e.out());
  if (e) impl_->Fail("setting the frame rate", e);
  return frame_rate();
}

PixelFormat AravisCamera::pixel_format() const {
  impl_->CheckAlive();
  Error e;
  const std::string name = Str(arv_camera_get_pixel_format_as_string(impl_->camera, e.out()));
  if (e) impl_->Fail("reading the pixel format", e);
  return FromDeviceName(name);
}

void AravisCamera::set_pixel_format(PixelFormat format) {
  if (impl_->mode == Impl::Mode::kStreaming)
    throw std::logic_error(impl_->Name() + " is streaming; stop the stream to change the format");
  std::string entry;
  for (const auto& f : impl_->device_formats)
    if (f.first == format) entry = f.second;
  if (entry.empty()) {
    std::string offered;
    for (const auto& f : impl_->device_formats) offered += (offered.empty() ? "" : ", ") + f.second;
    throw std::invalid_argument(impl_->Name() + " does not offer pixel format " +
                                PixelFormatName(format) + "; it offers " + offered);
  }
  impl_->CheckAlive();
  impl_->StopAcquisitionQuietly();  // the payload size changes
  Error e;
  arv_camera_set_pixel_format_from_string(impl_->camera, entry.c_str(), e.out());
  if (e) impl_->Fail("setting pixel format " + entry, e);
}

Frame AravisCamera::Snap(int timeout_ms) { return impl_->Snap(timeout_ms); }

void AravisCamera::StartStream(FrameCallback callback) {
  if (!callback) throw std::invalid_argument("StartStream needs a callback");
  impl_->StartStream(std::move(callback), &demosaic_);
}

void AravisCamera::StopStream() { impl_->StopStream(); }

bool AravisCamera::streaming() const { return impl_->mode == Impl::Mode::kStreaming; }

FrameStream::Stats AravisCamera::stream_stats() const { return impl_->frames.stats(); }

bool AravisCamera::connected() const { return !impl_->lost; }

void AravisCamera::SetRegion(int x, int y, int width, int height) {
  if (impl_->mode == Impl::Mode::kStreaming)
    throw std::logic_error(impl_->Name() + " is streaming; stop the stream to change the region");
  if (x < 0 || y < 0 || width < 1 || height < 1)
    throw std::invalid_argument("region " + std::to_string(x) + ", " + std::to_string(y) + ", " +
                                std::to_string(width) + " x " + std::to_string(height) +
                                " is not a valid region of interest");
  impl_->CheckAlive();
  impl_->StopAcquisitionQuietly();
  Error e;
  arv_camera_set_region(impl_->camera, x, y, width, height, e.out());
  if (e) impl_->Fail("setting the region of interest", e);
  impl_->ReadRegion();
}

void AravisCamera::SetFeature(const std::string& name, const std::string& value) {
  impl_->CheckAlive();
  ArvDevice* device = arv_camera_get_device(impl_->camera);
  ArvGcFeatureNode* node = AsFeatureNode(arv_device_get_feature(device, name.c_str()));
  if (!node) throw std::invalid_argument(impl_->Name() + " has no feature '" + name + "'");
  Error e;
  arv_gc_feature_node_set_value_from_string(node, value.c_str(), e.out());
  if (e) impl_->Fail("setting " + name + " to '" + value + "'", e);
}

std::string AravisCamera::GetFeature(const std::string& name) const {
  impl_->CheckAlive();
  ArvDevice* device = arv_camera_get_device(impl_->camera);
  ArvGcFeatureNode* node = AsFeatureNode(arv_device_get_feature(device, name.c_str()));
  if (!node) throw std::invalid_argument(impl_->Name() + " has no feature '" + name + "'");
  Error e;
  const char* v = arv_gc_feature_node_get_value_as_string(node, e.out());
  if (e) impl_->Fail("reading " + name, e);
  return Str(v);
}

std::vector<CameraInfo> ListAravisCameras() {
  std::lock_guard<std::mutex> lock(DiscoveryMutex());
  arv_update_device_list();
  std::vector<CameraInfo> out;
  const unsigned n = arv_get_n_devices();
  for (unsigned i = 0; i < n; ++i) {
    CameraInfo c;
    c.id = Str(arv_get_device_id(i));
    c.vendor = Str(arv_get_device_vendor(i));
    c.model = Str(arv_get_device_model(i));
    c.serial = Str(arv_get_device_serial_nbr(i));
    c.backend = BackendOf(Str(arv_get_device_protocol(i)));
    out.push_back(c);
  }
  return out;
}

void EnableAravisFakeCamera() { arv_enable_interface("Fake"); }

}  // namespace sp::hw
