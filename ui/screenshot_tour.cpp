#include "ui/screenshot_tour.h"

#include <QDockWidget>
#include <QPixmap>
#include <QTabWidget>
#include <QTimer>
#include <algorithm>
#include <memory>

#include "ui/acquisition/acquisition_panel.h"
#include "ui/acquisition/error_chart.h"
#include "ui/acquisition/levels_view.h"
#include "ui/acquisition/setup_checklist_dialog.h"
#include "ui/calibration/calibration_wizard.h"
#include "ui/devices/devices_panel.h"
#include "ui/hierarchy/hierarchy_view.h"
#include "ui/image/image_view.h"
#include "ui/main_window.h"
#include "ui/preview/preview_panel.h"
#include "ui/relight/relight_view.h"
#include "ui/validation/validation_view.h"

namespace sp::ui {

ScreenshotTour::ScreenshotTour(MainWindow* window, TourOptions options, QObject* parent)
    : QObject(parent), window_(window), options_(std::move(options)) {
  deadline_ = new QTimer(this);
  deadline_->setSingleShot(true);
  connect(deadline_, &QTimer::timeout, this,
          [this] { fail(tr("the tour did not finish within %1 s").arg(options_.timeout_s)); });
}

void ScreenshotTour::start() {
  deadline_->start(options_.timeout_s * 1000);
  window_->tabs()->setCurrentWidget(window_->relightView());
  // Engine captures in the preview while the run goes on: one shot, mid-run.
  connect(window_->acquisitionPanel()->session(), &AcquisitionSession::levelFinished, this,
          [this](const core::LevelStats& s) {
            const auto source = window_->acquisitionPanel()->session()->source();
            if (engine_shot_ || s.level < 3 || !source || source->spec().scene != options_.scene)
              return;
            engine_shot_ = true;
            grab(window_->previewDock(), QStringLiteral("preview-acquiring"));
            grab(window_->acquisitionDock(), QStringLiteral("acquisition-running"));
          });
  // The hierarchy following the run: one shot of a partial tensor, mid-run.
  connect(window_->acquisitionPanel()->session(), &AcquisitionSession::levelSnapshot, this,
          [this](int level, std::shared_ptr<const core::HierarchicalTensor>) {
            const auto source = window_->acquisitionPanel()->session()->source();
            if (live_shot_ != LiveShot::kWanted || level < 3 || !source ||
                source->spec().scene != options_.scene)
              return;
            live_shot_ = LiveShot::kPending;
            HierarchyView* h = window_->hierarchyView();
            window_->tabs()->setCurrentWidget(h);
            waitFor(
                tr("the hierarchy mid-run"),
                [h] { return h->countsUpToDate() && h->sliceUpToDate(); },
                [this, h] {
                  grab(h, QStringLiteral("hierarchy-acquiring"));
                  window_->tabs()->setCurrentWidget(window_->relightView());
                  live_shot_ = LiveShot::kDone;
                });
          });
  acquireMain();
}

void ScreenshotTour::waitFor(const QString& what, std::function<bool()> ready,
                             std::function<void()> then) {
  if (finished_) return;
  emit progress(tr("waiting for %1").arg(what));
  auto* timer = new QTimer(this);
  timer->setInterval(50);
  connect(timer, &QTimer::timeout, this, [this, timer, ready, then] {
    if (finished_) {
      timer->deleteLater();
      return;
    }
    if (!ready()) return;
    timer->stop();
    timer->deleteLater();
    // One more moment for layouts and charts to settle before the picture.
    QTimer::singleShot(250, this, [this, then] {
      if (!finished_) then();
    });
  });
  timer->start();
}

void ScreenshotTour::grab(QWidget* widget, const QString& name) {
  const QString path = options_.dir + QLatin1Char('/') + name + QStringLiteral(".png");
  if (!widget->grab().save(path)) {
    fail(tr("cannot write %1").arg(path));
    return;
  }
  written_ << path;
  emit progress(tr("wrote %1").arg(path));
}

void ScreenshotTour::fail(const QString& message) {
  if (finished_) return;
  finished_ = true;
  deadline_->stop();
  emit finished(false, message);
}

void ScreenshotTour::acquireMain() {
  AcquisitionPanel* p = window_->acquisitionPanel();
  SourceSpec spec;
  spec.scene = options_.scene;
  spec.width = options_.width;
  spec.height = options_.height;
  p->setSourceSpec(spec);
  p->setMethod(core::Method::kSymmetric);
  // 1% of the real rig's pace (about 20 ms a capture): slow enough to watch the levels go by.
  p->setPace(0.01);
  run_done_ = false;
  auto connection = std::make_shared<QMetaObject::Connection>();
  *connection =
      connect(p, &AcquisitionPanel::runFinished, this,
              [this, connection](std::shared_ptr<const core::RunOutcome> o) {
                disconnect(*connection);
                if (!o->error.empty() || !o->run.result.tensor) {
                  fail(tr("the acquisition failed: %1").arg(QString::fromStdString(o->error)));
                  return;
                }
                run_done_ = true;
                frames_at_run_end_ = window_->previewPanel()->framesShown();
                if (live_shot_ == LiveShot::kWanted) {
                  fail(tr("the run ended before the hierarchy could be shown mid-run"));
                  return;
                }
                waitFor(
                    tr("the hierarchy's mid-run picture"),
                    [this] { return live_shot_ == LiveShot::kDone; }, [this] { afterMainRun(); });
              });
  p->start();
}

void ScreenshotTour::afterMainRun() {
  RelightView* r = window_->relightView();
  const double w = r->tensor()->width(), h = r->tensor()->height();
  Brush b = r->brush();
  b.radius_px = std::max(2.0, w / 14);
  b.intensity = 1;
  b.rgb[0] = 1.0;
  b.rgb[1] = 0.85;
  b.rgb[2] = 0.55;
  r->setBrush(b);
  // On a black pattern: a warm vertical bar on the left plane (its glow on the right plane is
  // the inter-reflection, as in the paper's Fig. 2 e), a cool dab on the right plane.
  r->clearPattern();
  r->beginStroke({w * 0.28, h * 0.2});
  for (int k = 1; k <= 12; ++k) r->continueStroke({w * 0.28, h * (0.2 + 0.6 * k / 12.0)});
  r->endStroke();
  b.rgb[0] = 0.45;
  b.rgb[1] = 0.7;
  b.rgb[2] = 1.0;
  b.radius_px = std::max(2.0, w / 10);
  r->setBrush(b);
  r->beginStroke({w * 0.72, h * 0.45});
  r->continueStroke({w * 0.76, h * 0.55});
  r->endStroke();
  r->setExposure(2.0);
  waitFor(
      tr("the relit image"), [r] { return r->upToDate() && r->relitImage() != nullptr; },
      [this] { shootRelight(); });
}

void ScreenshotTour::shootRelight() {
  window_->tabs()->setCurrentWidget(window_->relightView());
  QTimer::singleShot(200, this, [this] {
    grab(window_->relightView(), QStringLiteral("relight"));
    grab(window_, QStringLiteral("main-window"));
    shootHierarchy();
  });
}

void ScreenshotTour::shootHierarchy() {
  HierarchyView* h = window_->hierarchyView();
  window_->tabs()->setCurrentWidget(h);
  const int line = std::max(0, int(h->tensor()->height() * 0.4));
  h->setScanline(line);
  waitFor(
      tr("the hierarchy"),
      [h, line] { return h->countsUpToDate() && h->sliceUpToDate() && h->slice()->y == line; },
      [this, h] {
        // Inspect the largest off-diagonal rank-1 block of the slice (inter-reflection).
        const ScanlineSlice* s = h->slice();
        int32_t best = -1;
        int64_t area = 0;
        for (const SliceRect& r : s->rects) {
          const core::Node& n = h->tensor()->node(r.node);
          if (n.kind != core::NodeKind::kRank1 || n.diagonal()) continue;
          const int64_t a = int64_t(r.cam_w) * r.proj_w;
          if (a > area) {
            area = a;
            best = r.node;
          }
        }
        if (best >= 0) h->selectNode(best);
        QTimer::singleShot(250, this, [this, h] {
          grab(h, QStringLiteral("hierarchy"));
          shootValidation();
        });
      });
}

void ScreenshotTour::shootValidation() {
  ValidationView* v = window_->validationView();
  window_->tabs()->setCurrentWidget(v);
  if (v->sampleCount() == 0) {
    fail(tr("the run left no validation captures"));
    return;
  }
  // The run's own validation captures first: a line-light one, where errors show.
  int line = 0;
  for (int k = 0; k < v->sampleCount(); ++k)
    if (v->runValidation()->validation_samples[size_t(k)].probe.cls == core::LightClass::kLine) {
      line = k;
      break;
    }
  v->selectSample(line);
  QTimer::singleShot(250, this, [this, v] {
    grab(v, QStringLiteral("validation-captures"));
    shootPaintedValidation();
  });
}

void ScreenshotTour::shootPaintedValidation() {
  ValidationView* v = window_->validationView();
  v->setPatternChoice(ValidationView::kPainted);
  auto flag = std::make_shared<bool>(false);
  auto c1 = std::make_shared<QMetaObject::Connection>();
  *c1 = connect(v, &ValidationView::validated, this, [flag, c1](double) {
    *flag = true;
    QObject::disconnect(*c1);
  });
  v->validate();
  waitFor(
      tr("the validation"), [flag] { return *flag; },
      [this, v] {
        grab(v, QStringLiteral("validation"));
        shootDocks();
      });
}

void ScreenshotTour::shootDocks() {
  window_->tabs()->setCurrentWidget(window_->relightView());
  PreviewPanel* p = window_->previewPanel();
  const int seen = frames_at_run_end_;
  waitFor(
      tr("a live preview frame"),
      [p, seen] { return !p->engineMode() && p->framesShown() > seen + 2; },
      [this] {
        grab(window_->acquisitionDock(), QStringLiteral("acquisition"));
        grab(window_->levelsDock(), QStringLiteral("levels"));
        grab(window_->previewDock(), QStringLiteral("preview"));
        window_->devicesDock()->raise();
        QTimer::singleShot(250, this, [this] {
          grab(window_->devicesDock(), QStringLiteral("devices"));
          window_->previewDock()->raise();
          if (options_.lightfield)
            acquireLightfield();
          else
            shootDevices();
        });
      });
}

void ScreenshotTour::acquireLightfield() {
  AcquisitionPanel* p = window_->acquisitionPanel();
  SourceSpec spec;
  spec.scene = "lightfield-3x3";
  spec.width = options_.lightfield_size;
  spec.height = options_.lightfield_size;
  // The main run's curve stays in the chart beside this one; a few levels suffice.
  p->setSourceSpec(spec);
  auto connection = std::make_shared<QMetaObject::Connection>();
  *connection = connect(
      p, &AcquisitionPanel::runFinished, this,
      [this, connection](std::shared_ptr<const core::RunOutcome> o) {
        disconnect(*connection);
        if (!o->error.empty() || !o->run.result.tensor) {
          fail(tr("the light-field acquisition failed: %1").arg(QString::fromStdString(o->error)));
          return;
        }
        afterLightfieldRun();
      });
  p->setMaxLevels(options_.lightfield_levels);
  p->start();
}

void ScreenshotTour::afterLightfieldRun() {
  window_->acquisitionPanel()->setMaxLevels(-1);
  RelightView* r = window_->relightView();
  const ViewLayout& l = r->layout();
  if (!l.tiled()) {
    fail(tr("the light field has no 3 x 3 layout"));
    return;
  }
  r->clearPattern();
  r->setPaintTile(4);
  const core::Block t = l.tiles[4];
  Brush b = r->brush();
  b.radius_px = std::max(2.0, t.w / 6.0);
  b.rgb[0] = 1.0;
  b.rgb[1] = 0.9;
  b.rgb[2] = 0.7;
  b.intensity = 1;
  r->setBrush(b);
  r->beginStroke({t.x + t.w * 0.3, t.y + t.h * 0.3});
  for (int k = 1; k <= 8; ++k)
    r->continueStroke({t.x + t.w * (0.3 + 0.4 * k / 8.0), t.y + t.h * (0.3 + 0.4 * k / 8.0)});
  r->endStroke();
  r->setViewTile(-1);
  r->setExposure(2.0);
  window_->tabs()->setCurrentWidget(r);
  waitFor(
      tr("the relit light field"), [r] { return r->upToDate() && r->relitImage() != nullptr; },
      [this, r] {
        grab(r, QStringLiteral("relight-3x3"));
        r->setViewTile(4);
        QTimer::singleShot(200, this, [this, r] {
          grab(r->relitDisplay(), QStringLiteral("relight-3x3-view5"));
          shootDevices();
        });
      });
}

void ScreenshotTour::shootDevices() {
  if (options_.device_camera.empty()) {
    done();
    return;
  }
  DevicesPanel* d = window_->devicesPanel();
  PreviewPanel* p = window_->previewPanel();
  d->setProjectorScreen(QString::fromStdString(options_.device_screen));
  d->setCameraId(QString::fromStdString(options_.device_camera));
  p->setPattern(PreviewPatternKind::kFocusTarget);
  window_->previewDock()->raise();
  const int seen = p->framesShown();
  waitFor(
      tr("the live preview on camera %1").arg(QString::fromStdString(options_.device_camera)),
      [p, seen] { return p->deviceMode() && p->framesShown() > seen + 5; },
      [this, p] {
        grab(window_->previewDock(), QStringLiteral("preview-devices"));
        AcquisitionPanel* a = window_->acquisitionPanel();
        a->showChecklist();
        a->runChecklist();
        waitFor(
            tr("the set-up checklist"), [a] { return !a->checklistRunning(); },
            [this, a] {
              grab(a->checklistDialog(), QStringLiteral("checklist"));
              a->checklistDialog()->hide();
              window_->devicesPanel()->setCameraId(QString::fromLatin1(DeviceChoice::kLabCamera));
              window_->devicesPanel()->setProjectorScreen(QStringLiteral("virtual"));
              done();
            });
      });
}

void ScreenshotTour::done() {
  if (finished_) return;
  // The calibration wizard's pages, run on the virtual lab's mirror-array rig.
  QString calibration_error;
  written_ << WriteCalibrationScreenshots(options_.dir, &calibration_error);
  if (!calibration_error.isEmpty()) {
    fail(tr("the calibration wizard: %1").arg(calibration_error));
    return;
  }
  finished_ = true;
  deadline_->stop();
  emit finished(true, tr("wrote %1 screenshots to %2").arg(written_.size()).arg(options_.dir));
}

}  // namespace sp::ui
