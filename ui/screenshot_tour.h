#pragma once

#include <QObject>
#include <QString>
#include <functional>
#include <string>

QT_BEGIN_NAMESPACE
class QTimer;
class QWidget;
QT_END_NAMESPACE

namespace sp::ui {

class MainWindow;

// What the screenshot tour does.
struct TourOptions {
  QString dir;                            // where the PNGs go (must exist)
  std::string scene = "groove-textured";  // the main scene, acquired completely
  int width = 64;                         // its ray image size
  int height = 64;
  bool lightfield = true;     // also relight the 3 x 3 light field
  int lightfield_size = 96;   // its ray image side (3 x 3 tiles)
  int lightfield_levels = 5;  // levels acquired for it (a progressive tensor)
  int timeout_s = 540;        // gives up after this long
  // The live preview and the set-up checklist on a hardware camera: a hw::OpenCamera id
  // ("virtual", the hardware layer's simulated camera with its own projector, or an Aravis id)
  // and the projector's screen (an index, or "virtual" for none); empty camera: not shot.
  std::string device_camera = "virtual";
  std::string device_screen = "virtual";
};

// Drives the main window through every view and writes one PNG per view: a short acquisition
// on a small scene (its live preview and the hierarchy mid-run, table and chart), the hierarchy
// view on a scanline with a node picked, a painted relighting, the run's validation captures and
// a validation against the virtual lab, the devices, (optionally) the 3 x 3 light field relit
// in one projector tile, and the live preview and set-up checklist on a hardware camera.
// Event-driven: each step starts when the previous one's result is shown (checked on a timer),
// never by spinning an event loop. Emits finished() once.
//
//   ScreenshotTour tour(&window, {.dir = "build/screenshots"});
//   QObject::connect(&tour, &ScreenshotTour::finished, &app, [&](bool ok) { app.exit(ok ? 0 : 1);
//   }); tour.start();
//
// GUI thread only.
class ScreenshotTour : public QObject {
  Q_OBJECT

 public:
  ScreenshotTour(MainWindow* window, TourOptions options, QObject* parent = nullptr);
  void start();
  QStringList written() const { return written_; }

 signals:
  void finished(bool ok, const QString& message);
  void progress(const QString& message);

 private:
  void waitFor(const QString& what, std::function<bool()> ready, std::function<void()> then);
  void grab(QWidget* widget, const QString& name);
  void fail(const QString& message);
  void acquireMain();
  void afterMainRun();
  void shootRelight();
  void shootHierarchy();
  void shootValidation();
  void shootPaintedValidation();
  void shootDocks();
  void acquireLightfield();
  void afterLightfieldRun();
  void shootDevices();
  void done();

  MainWindow* window_;
  TourOptions options_;
  QStringList written_;
  bool finished_ = false;
  bool run_done_ = false;
  bool engine_shot_ = false;
  int frames_at_run_end_ = 0;
  enum class LiveShot { kWanted, kPending, kDone };
  LiveShot live_shot_ = LiveShot::kWanted;  // the hierarchy's picture during the main run
  QTimer* deadline_ = nullptr;
};

}  // namespace sp::ui
