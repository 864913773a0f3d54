#include "ui/preview/preview_projector.h"

#include <QGuiApplication>
#include <QPointer>
#include <QScreen>
#include <exception>

#include "hw/projector/screen_projector.h"
#include "hw/projector/virtual_projector.h"

namespace sp::ui {

PreviewProjector::PreviewProjector(QObject* parent) : QObject(parent) {
  // A screen that comes back (plugged in again) gets the pattern again.
  connect(qApp, &QGuiApplication::screenAdded, this, [this] {
    if (active_ && !window_ && !simulated_) update();
  });
}

PreviewProjector::~PreviewProjector() = default;

void PreviewProjector::setScreen(const QString& screen) {
  const QString s = screen == QLatin1String("virtual") ? QString() : screen;
  if (s == screen_) return;
  window_.reset();
  screen_ = s;
  update();
}

void PreviewProjector::setSimulated(std::shared_ptr<hw::VirtualProjector> projector) {
  if (projector == simulated_) return;
  simulated_ = std::move(projector);
  if (simulated_) window_.reset();  // its camera sees its own projector, not a screen
  update();
}

void PreviewProjector::setPattern(const PreviewPatternChoice& choice,
                                  std::shared_ptr<const core::Image> painted, int painted_width,
                                  int painted_height) {
  choice_ = choice;
  painted_ = std::move(painted);
  painted_width_ = painted_width;
  painted_height_ = painted_height;
  update();
}

void PreviewProjector::setActive(bool active) {
  active_ = active;
  if (active) released_ = false;
  update();
}

void PreviewProjector::release() {
  released_ = true;
  window_.reset();
  simulated_.reset();
  shown_ = core::Image();
  setStatus(tr("Projector released"));
}

int PreviewProjector::width() const {
  if (simulated_) return simulated_->width();
  return window_ ? window_->width() : 0;
}

int PreviewProjector::height() const {
  if (simulated_) return simulated_->height();
  return window_ ? window_->height() : 0;
}

bool PreviewProjector::open() const { return simulated_ || window_; }

void PreviewProjector::ensureOpen() {
  if (released_ || simulated_ || window_ || screen_.isEmpty()) return;
  try {
    hw::ScreenProjectorOptions o;
    o.screen = screen_.toStdString();
    o.settle_ms = 0;  // nothing waits for it
    window_ = std::make_shared<hw::ScreenProjector>(o);
    QPointer<PreviewProjector> self(this);
    window_->set_on_disconnected([self](const std::string& message) {
      // On the GUI thread, inside the projector's own handler: the window is hidden already;
      // let it go once the handler has returned.
      const QString why = QString::fromStdString(message);
      QMetaObject::invokeMethod(
          self,
          [self, why] {
            if (!self) return;
            self->window_.reset();
            self->setStatus(
                tr("Projector screen gone: %1. The pattern comes back with the screen.").arg(why));
          },
          Qt::QueuedConnection);
    });
  } catch (const std::exception& e) {
    window_.reset();
    setStatus(tr("No projector: %1").arg(QString::fromStdString(e.what())));
  }
}

void PreviewProjector::update() {
  if (released_) return;
  ensureOpen();
  const int w = width(), h = height();
  if (w <= 0 || h <= 0) {
    if (screen_.isEmpty() && !simulated_) setStatus(tr("No projector screen chosen"));
    return;
  }
  shown_ = active_ ? PreviewPattern(choice_, w, h, painted_.get(), painted_width_, painted_height_)
                   : core::Image::Zero(int64_t(w) * h, 1);
  try {
    if (simulated_) {
      simulated_->Show(shown_);
      setStatus(active_ ? tr("Pattern on the virtual camera's projector (%1 \u00d7 %2)").arg(w).arg(h)
                        : tr("Virtual camera's projector dark"));
    } else {
      window_->Post(shown_);
      const QString where = tr("screen %1 '%2'")
                                .arg(window_->screen_index())
                                .arg(QString::fromStdString(window_->screen_name()));
      setStatus(active_ ? tr("Pattern full screen on %1 (%2 \u00d7 %3, pixel for pixel)")
                              .arg(where)
                              .arg(w)
                              .arg(h)
                        : tr("Projector %1 dark").arg(where));
    }
  } catch (const std::exception& e) {
    window_.reset();
    setStatus(tr("The projector cannot show the pattern: %1").arg(QString::fromStdString(e.what())));
  }
}

void PreviewProjector::setStatus(const QString& status) {
  if (status == status_) return;
  status_ = status;
  emit statusChanged(status_);
}

}  // namespace sp::ui
