#pragma once

#include <QWidget>
#include <atomic>
#include <memory>
#include <vector>

#include "ui/common/latest_slot.h"
#include "ui/common/metatypes.h"
#include "ui/devices/device_choice.h"
#include "ui/preview/preview_controller.h"
#include "ui/preview/preview_patterns.h"

QT_BEGIN_NAMESPACE
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QGridLayout;
class QLabel;
class QPushButton;
class QSettings;
class QSlider;
class QSpinBox;
QT_END_NAMESPACE

namespace sp::ui {

class DeviceCameraPreview;
class HistogramWidget;
class ImageView;
class PreviewProjector;
struct DevicePreviewFrame;
struct DevicePreviewStatus;

// The live preview: the camera image and the pattern the projector shows, with the camera's
// exposure (logarithmic slider) and gain, a histogram of the sensor values and an overlay of the
// saturated pixels. Frames arrive through latest-wins slots: the newest is shown, none queue up.
// - On the virtual lab (its camera checked in the devices panel), it runs the lab's camera live
//   (PreviewController) on a chosen pattern.
// - On hardware devices (setDevices with another camera), it streams the chosen camera
//   (DeviceCameraPreview: exposure, gain, pixel format and frame rate within the camera's
//   ranges, raw or demosaiced, HDR through the rig's bracket and merge) and shows the pattern
//   full screen on the chosen projector screen, pixel for pixel (PreviewProjector); the
//   exposure is the one acquisitions on the devices take as their bracket's base
//   (exposureChosen). A camera that goes away pauses the view with a message, and it comes back
//   by itself; while anything else holds the devices (DeviceLease) the view lets go of them.
// - During an acquisition it shows the engine's own HDR captures and the pattern of each,
//   tone-mapped (or rendered as the camera would see them at the chosen exposure).
//
//   PreviewPanel p;
//   p.setSource(source);                       // live camera of this scene
//   p.setDevices(choice);                      // or the chosen hardware camera
//   p.setEngineMode(true); p.showCapture(f);   // during an acquisition
//
// GUI thread only.
class PreviewPanel : public QWidget {
  Q_OBJECT

 public:
  explicit PreviewPanel(QWidget* parent = nullptr);
  ~PreviewPanel() override;

  void setSource(std::shared_ptr<const AcquisitionSource> source);
  // The devices panel's choice: a hardware camera puts the preview on the devices.
  void setDevices(const DeviceChoice& devices);
  bool deviceMode() const { return device_mode_; }
  // The pattern shown (the pattern list's choice); a Gray-code bit for kGrayCode.
  void setPattern(PreviewPatternKind kind, int gray_bit = 0);
  PreviewPatternChoice pattern() const;
  // The pattern painted in the relighting view, shown when "Painted" is chosen.
  void setPaintedPattern(std::shared_ptr<const core::Image> pattern);
  // true: show the engine's captures (live camera held); false: back to the live camera.
  void setEngineMode(bool engine);
  bool engineMode() const { return engine_mode_; }
  void showCapture(std::shared_ptr<const core::CaptureFrame> frame);
  void setExposure(double exposure_us);
  double exposure() const;
  void setGain(double gain);
  double gain() const;
  void setLive(bool live);
  // HDR captures, tone-mapped (true), or single exposures at the chosen exposure and gain.
  void setHdr(bool hdr);
  // Device mode: the pixel format (one of the camera's) and the frame rate (frames/s).
  void setPixelFormat(const QString& format);
  void setFrameRate(double frames_per_s);
  // Device mode: Bayer mosaics shown raw (true) or demosaiced.
  void setRaw(bool raw);
  void loadSettings(QSettings& settings);
  void saveSettings(QSettings& settings) const;
  // Frames shown so far (live and engine), for tests.
  int framesShown() const { return frames_shown_; }
  HistogramWidget* histogram() const { return histogram_; }
  ImageView* cameraView() const { return camera_view_; }
  // Device mode: what the camera view says (live, lost, ...), the last frame shown, the
  // projector output, and the median delay from a frame's arrival to its display over the last
  // frames, milliseconds (-1 before any).
  QString deviceStatus() const;
  std::shared_ptr<const DevicePreviewFrame> lastDeviceFrame() const { return last_device_frame_; }
  PreviewProjector* projector() const { return projector_; }
  double displayLatencyMs() const;

 signals:
  void frameShown();
  // Device mode: the exposure set, which acquisitions on the devices take as their base.
  void exposureChosen(double exposure_us);
  void deviceStatusChanged(const QString& status);

 private:
  void buildUi();
  void deliverLive();
  void showDn(const core::Image& dn, int width, int height, int channels, double dark,
              double max_dn, double saturation_dn, const QString& note);
  void showHdr(const core::Image& value, int width, int height, double white, const QString& note);
  void showPattern(const core::Image& pattern, int width, int height);
  void applySettings();
  void choosePattern();
  void autoExposure();
  void updateLabels();
  void buildDeviceControls(QGridLayout* grid, int row);
  void applyDeviceState();
  void releaseDevices();
  void resumeDevices();
  void deliverDevice();
  void onDeviceStatus(const DevicePreviewStatus& status);
  void updateProjector();

  std::shared_ptr<const AcquisitionSource> source_;
  std::shared_ptr<const core::Image> painted_;
  bool engine_mode_ = false;
  int frames_shown_ = 0;
  double last_high_fraction_ = -1;  // 99.5% quantile of the last live frame, fraction of range

  QLabel* status_ = nullptr;
  ImageView* camera_view_ = nullptr;
  ImageView* pattern_view_ = nullptr;
  HistogramWidget* histogram_ = nullptr;
  QSlider* exposure_slider_ = nullptr;
  QLabel* exposure_label_ = nullptr;
  QSlider* gain_slider_ = nullptr;
  QLabel* gain_label_ = nullptr;
  QComboBox* pattern_combo_ = nullptr;
  QCheckBox* live_check_ = nullptr;
  QCheckBox* saturation_check_ = nullptr;
  QCheckBox* hdr_check_ = nullptr;
  QPushButton* auto_button_ = nullptr;
  QSpinBox* gray_bit_ = nullptr;
  // Device mode only.
  QWidget* device_row_ = nullptr;
  QComboBox* format_combo_ = nullptr;
  QDoubleSpinBox* rate_spin_ = nullptr;
  QCheckBox* raw_check_ = nullptr;
  QLabel* stats_label_ = nullptr;

  DeviceChoice devices_;
  bool device_mode_ = false;
  bool devices_released_ = false;  // another part of the application holds the devices
  int lease_holder_ = 0;
  double gain_min_ = 0, gain_max_ = 0;  // device mode: the camera's gain range
  QString device_status_;
  std::shared_ptr<const DevicePreviewFrame> last_device_frame_;
  std::vector<double> latencies_ms_;  // the last frames' arrival-to-display delays
  std::atomic<uint64_t> gui_replaced_{0};  // device frames the GUI dropped for newer ones
  PreviewProjector* projector_ = nullptr;

  LatestSlot<std::shared_ptr<const PreviewFrame>> live_slot_;
  LatestSlot<std::shared_ptr<const DevicePreviewFrame>> device_slot_;
  std::unique_ptr<PreviewController> controller_;  // last: stopped first
  std::unique_ptr<DeviceCameraPreview> device_;
};

}  // namespace sp::ui
