#pragma once

#include <QObject>
#include <QString>
#include <memory>

#include "core/tensor/image.h"
#include "ui/preview/preview_patterns.h"

namespace sp::hw {
class ScreenProjector;
class VirtualProjector;
}  // namespace sp::hw

namespace sp::ui {

// The projector while the live preview runs on hardware devices: the preview's pattern, made
// at the projector's own size and shown pixel for pixel full screen on the chosen screen (a
// hw::ScreenProjector), or on the simulated projector of the hardware layer's virtual camera.
// Dark (all black) while the preview is not live; its window closes when the screen goes away
// (hw::ScreenProjector hides it at once) and opens again when a screen of that name comes back.
// release() closes it for whoever needs the screen (an acquisition, a calibration).
//
//   PreviewProjector p;
//   p.setScreen("HDMI-1");  p.setPattern({PreviewPatternKind::kFocusTarget});  p.setActive(true);
//
// GUI thread only; it never waits for the display (patterns are posted, not shown and waited).
class PreviewProjector : public QObject {
  Q_OBJECT

 public:
  explicit PreviewProjector(QObject* parent = nullptr);
  ~PreviewProjector() override;

  // The projector's screen by name or index; empty or "virtual": none.
  void setScreen(const QString& screen);
  // The hardware layer's virtual camera's own projector (null: none); it takes the pattern
  // instead of a screen.
  void setSimulated(std::shared_ptr<hw::VirtualProjector> projector);
  // The pattern; a painted one is over painted_width x painted_height rays.
  void setPattern(const PreviewPatternChoice& choice,
                  std::shared_ptr<const core::Image> painted = nullptr, int painted_width = 0,
                  int painted_height = 0);
  // Shows the pattern (true) or black (false).
  void setActive(bool active);
  // Closes the window and lets the simulated projector go; setActive(true) opens it again.
  void release();

  // What the projector does now, a sentence.
  QString status() const { return status_; }
  // The projector's size (0 x 0 when none is open) and the image last sent to it.
  int width() const;
  int height() const;
  const core::Image& shown() const { return shown_; }
  bool open() const;

 signals:
  void statusChanged(const QString& status);

 private:
  void ensureOpen();
  void update();
  void setStatus(const QString& status);

  QString screen_;
  std::shared_ptr<hw::VirtualProjector> simulated_;
  std::shared_ptr<hw::ScreenProjector> window_;
  PreviewPatternChoice choice_;
  std::shared_ptr<const core::Image> painted_;
  int painted_width_ = 0;
  int painted_height_ = 0;
  bool active_ = false;
  bool released_ = false;
  core::Image shown_;
  QString status_;
};

}  // namespace sp::ui
