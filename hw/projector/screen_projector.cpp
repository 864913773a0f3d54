#include "hw/projector/screen_projector.h"

#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QRasterWindow>
#include <QScreen>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include "hw/screen/gui_thread.h"
#include "hw/screen/screens.h"

namespace sp::hw {

namespace {

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A pattern as 8-bit RGB, pixel for pixel.
QImage ToQImage(const core::Image& pattern, int width, int height, double dpr) {
  QImage img(width, height, QImage::Format_RGB32);
  const bool grey = pattern.cols() == 1;
  for (int y = 0; y < height; ++y) {
    auto* line = reinterpret_cast<QRgb*>(img.scanLine(y));
    for (int x = 0; x < width; ++x) {
      const Eigen::Index i = Eigen::Index(y) * width + x;
      // Values are checked to lie in [0, 1], so adding one half and truncating rounds.
      auto level = [&](int c) { return int(255.0 * pattern(i, grey ? 0 : c) + 0.5); };
      line[x] = qRgb(level(0), level(1), level(2));
    }
  }
  img.setDevicePixelRatio(dpr);
  return img;
}

}  // namespace

void ScreenProjectorOptions::Check() const {
  if (screen.empty())
    throw std::invalid_argument(
        "ScreenProjectorOptions::screen is empty; name the projector's "
        "screen by index (\"1\") or name (\"HDMI-1\")");
  if (!(settle_ms >= 0) || !std::isfinite(settle_ms))
    throw std::invalid_argument("the projector settle delay must be a finite number of ms >= 0, got " +
                                std::to_string(settle_ms));
}

// What the window (GUI thread) and the callers (any thread) share.
struct ScreenProjector::State {
  std::mutex mutex;
  std::condition_variable changed;
  QImage pending;          // the newest posted pattern
  uint64_t posted = 0;     // number of the newest posted pattern
  uint64_t presented = 0;  // number of the newest presented pattern
  double presented_s = 0;  // when it was presented, steady clock seconds
  bool connected = true;
  std::string error;  // why not connected
  double settle_ms = 0;
  uint64_t shown = 0;
  std::function<void(const std::string&)> on_disconnected;
  std::string who;  // "projector 'screen:1'"

  void Disconnect(const std::string& message) {
    std::function<void(const std::string&)> callback;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!connected) return;
      connected = false;
      error = message;
      callback = on_disconnected;
    }
    changed.notify_all();
    if (callback) callback(message);
  }
};

// The fullscreen window. Counts a pattern as presented at the display update after the one
// that painted and flushed it.
class ScreenProjector::Window : public QRasterWindow {
 public:
  explicit Window(std::shared_ptr<State> state) : state_(std::move(state)) {}

 protected:
  void paintEvent(QPaintEvent*) override {
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      if (state_->posted > current_id_) {
        current_ = state_->pending;
        current_id_ = state_->posted;
      }
    }
    QPainter painter(this);
    painter.setCompositionMode(QPainter::CompositionMode_Source);
    if (current_.isNull())
      painter.fillRect(QRect(QPoint(0, 0), size()), Qt::black);
    else
      painter.drawImage(QPointF(0, 0), current_);
    painted_ = current_id_;
  }

  bool event(QEvent* e) override {
    if (e->type() == QEvent::UpdateRequest && flushed_ > presented_) {
      presented_ = flushed_;
      {
        std::lock_guard<std::mutex> lock(state_->mutex);
        state_->presented = presented_;
        state_->presented_s = NowSeconds();
      }
      state_->changed.notify_all();
    }
    const bool handled = QRasterWindow::event(e);
    if (painted_ > flushed_) {
      flushed_ = painted_;
      requestUpdate();  // the next display tick confirms it
    }
    return handled;
  }

 private:
  std::shared_ptr<State> state_;
  QImage current_;
  uint64_t current_id_ = 0;
  uint64_t painted_ = 0;
  uint64_t flushed_ = 0;
  uint64_t presented_ = 0;
};

ScreenProjector::ScreenProjector(ScreenProjectorOptions options)
    : options_(std::move(options)), state_(std::make_shared<State>()) {
  options_.Check();
  RequireGuiApplication("projector on screen '" + options_.screen + "'");
  if (!OnGuiThread()) throw std::logic_error("a ScreenProjector must be created on the GUI thread");
  QScreen* screen = FindScreen(options_.screen);  // throws "screen 'X' not found; screens: ..."
  screen_name_ = screen->name().toStdString();
  screen_index_ = ScreenIndex(screen);
  device_pixel_ratio_ = screen->devicePixelRatio();
  const QRect geometry = screen->geometry();
  width_ = int(std::lround(geometry.width() * device_pixel_ratio_));
  height_ = int(std::lround(geometry.height() * device_pixel_ratio_));
  state_->settle_ms = options_.settle_ms;
  state_->who = "projector 'screen:" + std::to_string(screen_index_) + "' ('" + screen_name_ + "')";

  window_ = new Window(state_);
  window_->setFlags(Qt::Window | Qt::FramelessWindowHint | Qt::WindowStaysOnTopHint);
  window_->setTitle(QStringLiteral("symphoto projector"));
  window_->setScreen(screen);
  window_->setGeometry(geometry);
  window_->setCursor(Qt::BlankCursor);
  window_->showFullScreen();

  std::shared_ptr<State> state = state_;
  Window* window = window_;
  const std::string gone = state_->who +
                           " was disconnected: its screen is gone. Plug the projector back in, "
                           "open it again and hand it to the rig.";
  QObject::connect(qGuiApp, &QGuiApplication::screenRemoved, window_,
                   [state, window, screen, gone](QScreen* removed) {
                     if (removed != screen) return;
                     window->hide();
                     state->Disconnect(gone);
                   });
  QObject::connect(window_, &QWindow::screenChanged, window_,
                   [state, window, screen, gone](QScreen* now) {
                     if (now == screen) return;
                     window->hide();
                     state->Disconnect(gone);
                   });
}

ScreenProjector::~ScreenProjector() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->connected = false;
    state_->error = state_->who + " was closed";
  }
  state_->changed.notify_all();
  delete window_;
}

ProjectorInfo ScreenProjector::info() const {
  return {"screen:" + std::to_string(screen_index_),
          "screen " + std::to_string(screen_index_) + " '" + screen_name_ + "' " +
              std::to_string(width_) + " x " + std::to_string(height_),
          "screen"};
}

uint64_t ScreenProjector::Post(const core::Image& pattern) {
  CheckPattern(pattern, width_, height_, state_->who);
  QImage image = ToQImage(pattern, width_, height_, device_pixel_ratio_);
  uint64_t id = 0;
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (!state_->connected)
      throw DeviceError(core::FaultKind::kDisconnected, state_->who, state_->error);
    state_->pending = std::move(image);
    id = ++state_->posted;
  }
  Window* window = window_;
  QMetaObject::invokeMethod(
      window_, [window] { window->update(); }, Qt::QueuedConnection);
  return id;
}

double ScreenProjector::WaitPresented(uint64_t id, int timeout_ms) {
  if (OnGuiThread())
    throw std::logic_error(state_->who +
                           ": waiting for a pattern on the GUI thread would block the window "
                           "that shows it; call Show() from a worker thread");
  std::unique_lock<std::mutex> lock(state_->mutex);
  const bool done = state_->changed.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] {
    return !state_->connected || state_->presented >= id;
  });
  if (!state_->connected)
    throw DeviceError(core::FaultKind::kDisconnected, state_->who, state_->error);
  if (!done)
    throw DeviceError(core::FaultKind::kTimeout, state_->who,
                      state_->who + " did not present the pattern within " +
                          std::to_string(timeout_ms) +
                          " ms. Check that the screen is on and the window visible (not minimised "
                          "or covered), and that the GUI thread's event loop is running.");
  return state_->presented_s;
}

void ScreenProjector::Show(const core::Image& pattern, int timeout_ms) {
  const uint64_t id = Post(pattern);
  const double presented_s = WaitPresented(id, timeout_ms);
  const double settle = settle_ms();
  const double wait_s = presented_s + settle * 1e-3 - NowSeconds();
  if (wait_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
  std::lock_guard<std::mutex> lock(state_->mutex);
  if (!state_->connected)
    throw DeviceError(core::FaultKind::kDisconnected, state_->who, state_->error);
  ++state_->shown;
}

double ScreenProjector::settle_ms() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->settle_ms;
}

void ScreenProjector::set_settle_ms(double settle_ms) {
  if (!(settle_ms >= 0) || !std::isfinite(settle_ms))
    throw std::invalid_argument("the projector settle delay must be a finite number of ms >= 0, got " +
                                std::to_string(settle_ms));
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->settle_ms = settle_ms;
}

bool ScreenProjector::connected() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->connected;
}

uint64_t ScreenProjector::patterns_shown() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->shown;
}

void ScreenProjector::set_on_disconnected(std::function<void(const std::string&)> callback) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->on_disconnected = std::move(callback);
}

std::shared_ptr<ScreenProjector> OpenScreenProjector(const ScreenProjectorOptions& options,
                                                     int timeout_ms) {
  options.Check();
  RequireGuiApplication("projector on screen '" + options.screen + "'");
  // Deleted on the GUI thread, whichever thread drops the last reference.
  auto destroy = [](ScreenProjector* p) {
    if (OnGuiThread())
      delete p;
    else
      QMetaObject::invokeMethod(
          qGuiApp, [p] { delete p; }, Qt::QueuedConnection);
  };
  // Shared with the GUI thread, which may still open the window after a timeout here.
  auto slot = std::make_shared<std::shared_ptr<ScreenProjector>>();
  RunOnGuiThread(
      [slot, options, destroy] {
        *slot = std::shared_ptr<ScreenProjector>(new ScreenProjector(options), destroy);
      },
      timeout_ms, "projector on screen '" + options.screen + "'");
  return *slot;
}

}  // namespace sp::hw
