#pragma once

#include <QWidget>
#include <memory>

#include "ui/common/latest_slot.h"
#include "ui/common/metatypes.h"
#include "ui/preview/preview_controller.h"

QT_BEGIN_NAMESPACE
class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;
class QSettings;
class QSlider;
QT_END_NAMESPACE

namespace sp::ui {

class HistogramWidget;
class ImageView;

// The live preview: the camera image and the pattern the projector shows, with the camera's
// exposure (logarithmic slider) and gain, a histogram of the sensor values and an overlay of the
// saturated pixels. Idle, it runs the virtual lab's camera live (PreviewController) on a chosen
// pattern; during an acquisition it shows the engine's own HDR captures and the pattern of
// each, tone-mapped (or rendered as the camera would see them at the chosen exposure). Frames
// arrive through latest-wins slots: the newest is shown, none queue up.
//
//   PreviewPanel p;
//   p.setSource(source);                       // live camera of this scene
//   p.setEngineMode(true); p.showCapture(f);   // during an acquisition
//
// GUI thread only.
class PreviewPanel : public QWidget {
  Q_OBJECT

 public:
  explicit PreviewPanel(QWidget* parent = nullptr);
  ~PreviewPanel() override;

  void setSource(std::shared_ptr<const AcquisitionSource> source);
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
  void loadSettings(QSettings& settings);
  void saveSettings(QSettings& settings) const;
  // Frames shown so far (live and engine), for tests.
  int framesShown() const { return frames_shown_; }
  HistogramWidget* histogram() const { return histogram_; }
  ImageView* cameraView() const { return camera_view_; }

 signals:
  void frameShown();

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

  LatestSlot<std::shared_ptr<const PreviewFrame>> live_slot_;
  std::unique_ptr<PreviewController> controller_;  // last: stopped first
};

}  // namespace sp::ui
