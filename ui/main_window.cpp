#include "ui/main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QScreen>
#include <QScrollArea>
#include <QSettings>
#include <QShowEvent>
#include <QStatusBar>
#include <QStyle>
#include <QTabWidget>
#include <cmath>
#include <cstring>
#include <exception>
#include <stdexcept>

#include "core/eval/acquisition_report.h"
#include "ui/acquisition/acquisition_panel.h"
#include "ui/acquisition/levels_view.h"
#include "ui/acquisition/resume_offer.h"
#include "ui/calibration/calibration_wizard.h"
#include "ui/common/file_warning.h"
#include "ui/devices/devices_panel.h"
#include "ui/hierarchy/hierarchy_view.h"
#include "ui/preview/preview_panel.h"
#include "ui/relight/relight_view.h"
#include "ui/validation/validation_view.h"

namespace sp::ui {

namespace {

// `panel` in a scroll area without a frame, so that the dock holding it can be shorter than the
// panel's own minimum on a small screen: it then scrolls up and down instead of drawing over
// its neighbours. Never narrower than the panel (with room for the scroll bar).
QScrollArea* Scrolled(QWidget* panel, QWidget* parent) {
  auto* area = new QScrollArea(parent);
  area->setWidgetResizable(true);
  area->setFrameShape(QFrame::NoFrame);
  area->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  area->setWidget(panel);
  area->setMinimumWidth(panel->minimumSizeHint().width() +
                        area->style()->pixelMetric(QStyle::PM_ScrollBarExtent));
  return area;
}

}  // namespace

MainWindow::MainWindow(QSettings* settings, QWidget* parent)
    : QMainWindow(parent), settings_(settings) {
  RegisterMetaTypes();
  setObjectName(QStringLiteral("MainWindow"));
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks |
                 QMainWindow::AllowNestedDocks);
  // The acquisition form runs the whole height, beside the Levels dock rather than above it,
  // so that its Start button is in view on a small screen.
  setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
  resize(1600, 1000);

  tabs_ = new QTabWidget(this);
  tabs_->setDocumentMode(true);
  relight_ = new RelightView(tabs_);
  hierarchy_ = new HierarchyView(tabs_);
  validation_ = new ValidationView(tabs_);
  tabs_->addTab(relight_, tr("Relighting"));
  tabs_->addTab(hierarchy_, tr("Hierarchy"));
  tabs_->addTab(validation_, tr("Validation"));
  setCentralWidget(tabs_);

  acquisition_ = new AcquisitionPanel(this);
  acquisition_dock_ = new QDockWidget(tr("Acquisition"), this);
  acquisition_dock_->setObjectName(QStringLiteral("AcquisitionDock"));
  acquisition_dock_->setWidget(Scrolled(acquisition_, acquisition_dock_));
  addDockWidget(Qt::LeftDockWidgetArea, acquisition_dock_);

  levels_dock_ = new QDockWidget(tr("Levels"), this);
  levels_dock_->setObjectName(QStringLiteral("LevelsDock"));
  levels_dock_->setWidget(acquisition_->levels());
  addDockWidget(Qt::BottomDockWidgetArea, levels_dock_);

  preview_ = new PreviewPanel(this);
  preview_dock_ = new QDockWidget(tr("Live preview"), this);
  preview_dock_->setObjectName(QStringLiteral("PreviewDock"));
  preview_dock_->setWidget(preview_);  // its images give way to a small screen: no scrolling
  addDockWidget(Qt::RightDockWidgetArea, preview_dock_);

  devices_ = new DevicesPanel(this);
  devices_dock_ = new QDockWidget(tr("Devices"), this);
  devices_dock_->setObjectName(QStringLiteral("DevicesDock"));
  devices_dock_->setWidget(Scrolled(devices_, devices_dock_));
  addDockWidget(Qt::RightDockWidgetArea, devices_dock_);
  tabifyDockWidget(preview_dock_, devices_dock_);
  preview_dock_->raise();
  resizeDocks({acquisition_dock_, preview_dock_}, {330, 380}, Qt::Horizontal);
  resizeDocks({levels_dock_}, {260}, Qt::Vertical);

  tensor_label_ = new QLabel(tr("no tensor"), this);
  // Its text grows with the tensor's description; the window must not grow with it (the
  // tooltip has the whole text).
  tensor_label_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  tensor_label_->setMinimumWidth(120);
  statusBar()->addPermanentWidget(tensor_label_, 1);

  connect(acquisition_, &AcquisitionPanel::sourceReady, this, &MainWindow::onSourceReady);
  connect(acquisition_, &AcquisitionPanel::statusMessage, this, &MainWindow::showStatus);
  connect(acquisition_, &AcquisitionPanel::sourceFailed, this, &MainWindow::showStatus);
  connect(acquisition_, &AcquisitionPanel::runStarted, this,
          [this] { preview_->setEngineMode(true); });
  connect(acquisition_->session(), &AcquisitionSession::frameCaptured, preview_,
          &PreviewPanel::showCapture);
  connect(acquisition_, &AcquisitionPanel::runFinished, this, &MainWindow::onRunFinished);
  connect(acquisition_->session(), &AcquisitionSession::levelSnapshot, this,
          &MainWindow::onLevelSnapshot);
  connect(devices_, &DevicesPanel::choiceChanged, acquisition_, &AcquisitionPanel::setDevices);
  // On hardware devices the preview streams the chosen camera; its exposure is the one
  // acquisitions there take as their bracket's base.
  connect(devices_, &DevicesPanel::choiceChanged, preview_, &PreviewPanel::setDevices);
  connect(preview_, &PreviewPanel::exposureChosen, devices_, &DevicesPanel::setExposure);
  connect(devices_, &DevicesPanel::choiceChanged, validation_, &ValidationView::setDevices);
  connect(acquisition_, &AcquisitionPanel::runStarted, validation_,
          [this] { validation_->setDevicesInUse(true); });
  connect(acquisition_, &AcquisitionPanel::runFinished, validation_,
          [this] { validation_->setDevicesInUse(false); });
  connect(acquisition_, &AcquisitionPanel::openSessionRequested, this,
          [this] { open_action_->trigger(); });
  connect(relight_, &RelightView::patternChanged, preview_, &PreviewPanel::setPaintedPattern);
  connect(relight_, &RelightView::patternChanged, validation_, &ValidationView::setPaintedPattern);

  buildMenus();
  default_state_ = saveState();
  restoreSettings();
  updateTitle();
}

MainWindow::~MainWindow() = default;

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = open_action_ = file->addAction(tr("&Open tensor\u2026"), this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Open a tensor"),
                                                      QString::fromStdString(session_.file),
                                                      tr("Hierarchical tensor (*.h5)"));
    if (!path.isEmpty()) openTensor(path);
  });
  open->setShortcut(QKeySequence::Open);
  QAction* save = file->addAction(tr("&Save tensor\u2026"), this, [this] {
    if (!session_.tensor) {
      showStatus(tr("There is no tensor to save: run an acquisition first."));
      return;
    }
    const QString suggestion =
        session_.file.empty() ? QString::fromStdString(session_.spec.scene + "-" +
                                                       std::to_string(session_.spec.width) + "x" +
                                                       std::to_string(session_.spec.height) + ".h5")
                              : QString::fromStdString(session_.file);
    const QString path = QFileDialog::getSaveFileName(this, tr("Save the tensor"), suggestion,
                                                      tr("Hierarchical tensor (*.h5)"));
    if (!path.isEmpty()) saveTensor(path);
  });
  save->setShortcut(QKeySequence::Save);
  file->addSeparator();
  file->addAction(tr("&Quit"), QKeySequence::Quit, this, &QWidget::close);

  QMenu* run = menuBar()->addMenu(tr("&Acquisition"));
  run->addAction(tr("&Start"), QKeySequence(Qt::Key_F5), acquisition_, &AcquisitionPanel::start);
  run->addAction(tr("Set-up &checklist\u2026"), acquisition_, &AcquisitionPanel::showChecklist)
      ->setToolTip(tr("Check exposure, settle delay, alignment and symmetry on the devices before "
                      "a capture"));
  run->addAction(tr("Calibration &wizard\u2026"), this, [this] {
    const DeviceChoice choice = devices_->choice();
    CalibrationWizard* w = OpenCalibrationWizard(this, choice);
    // A calibration of the devices is what their acquisitions use from then on.
    if (w)
      connect(w, &CalibrationWizard::calibrationWritten, devices_, &DevicesPanel::setCalibration);
  });
  run->addAction(tr("&Resume an interrupted acquisition\u2026"), this,
                 [this] { showStatus(OfferInterruptedRuns(this, acquisition_, devices_, true)); });
  run->addAction(tr("&Pause / resume"), QKeySequence(Qt::Key_F6), acquisition_,
                 &AcquisitionPanel::togglePause);
  run->addAction(tr("&Cancel"), QKeySequence(Qt::SHIFT | Qt::Key_F5), acquisition_,
                 &AcquisitionPanel::cancel);

  QMenu* view = menuBar()->addMenu(tr("&View"));
  for (QDockWidget* d : {acquisition_dock_, levels_dock_, preview_dock_, devices_dock_})
    view->addAction(d->toggleViewAction());
  view->addSeparator();
  tiles_action_ = view->addAction(tr("Ray image is &3 \u00d7 3 views"));
  tiles_action_->setCheckable(true);
  tiles_action_->setToolTip(
      tr("Split the ray image into the nine tiles of a 3 x 3 light field (for tensors without a "
         "session file)"));
  connect(tiles_action_, &QAction::toggled, this, [this] {
    if (session_.tensor) setTensorSession(session_);
  });
  view->addSeparator();
  view->addAction(tr("&Reset layout"), this, [this] { restoreState(default_state_); });

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&About symphoto"), this, [this] {
    QMessageBox::about(
        this, tr("About symphoto"),
        tr("<b>symphoto</b><br>Measures the light transport matrix of a scene by symmetric "
           "photography "
           "(Garg, Talvala, Levoy and Lensch, EGSR 2006): a hierarchical tensor of rank-1 blocks, "
           "acquired level by level with patterns scheduled by colouring the conflict graph's "
           "square."));
  });
}

void MainWindow::restoreSettings() {
  if (!settings_) {
    acquisition_->rebuildSource();
    return;
  }
  restoreGeometry(settings_->value(QStringLiteral("window/geometry")).toByteArray());
  restoreState(settings_->value(QStringLiteral("window/state")).toByteArray());
  preview_->loadSettings(*settings_);
  devices_->loadSettings(*settings_);
  acquisition_->loadSettings(*settings_);
  tabs_->setCurrentIndex(settings_->value(QStringLiteral("window/tab"), 0).toInt());
  const QString tensor = settings_->value(QStringLiteral("session/tensor")).toString();
  if (!tensor.isEmpty() && QFileInfo::exists(tensor)) openTensor(tensor);
}

void MainWindow::saveSettings() {
  if (!settings_) return;
  settings_->setValue(QStringLiteral("window/geometry"), saveGeometry());
  settings_->setValue(QStringLiteral("window/state"), saveState());
  settings_->setValue(QStringLiteral("window/tab"), tabs_->currentIndex());
  acquisition_->saveSettings(*settings_);
  preview_->saveSettings(*settings_);
  devices_->saveSettings(*settings_);
  settings_->setValue(QStringLiteral("session/tensor"), QString::fromStdString(session_.file));
  settings_->sync();
}

void MainWindow::closeEvent(QCloseEvent* event) {
  saveSettings();
  // Not the panel's Cancel: a run stopped by closing the window keeps its session, which the
  // next start offers to resume.
  acquisition_->session()->cancel();
  event->accept();
}

void MainWindow::onSourceReady(std::shared_ptr<const AcquisitionSource> source) {
  source_ = std::move(source);
  preview_->setSource(source_);
  validation_->setSource(source_);
  devices_->setCameraModel(source_->camera());
  showStatus(tr("Ready: %1 \u2014 %2")
                 .arg(QString::fromStdString(source_->spec().Label()),
                      QString::fromStdString(source_->description())));
}

namespace {

// A tensor session's source: the current acquisition's, at the size it measured (a
// calibration's, when the source goes through one).
void DescribeSource(const AcquisitionPanel& acquisition, TensorSession* s) {
  if (auto src = acquisition.session()->source()) {
    s->spec = src->spec();
    s->spec.width = src->width();
    s->spec.height = src->height();
    s->spec_known = true;
  }
}

}  // namespace

void MainWindow::onRunFinished(std::shared_ptr<const core::RunOutcome> outcome) {
  preview_->setEngineMode(false);
  if (!outcome->run.result.tensor) {
    // A failed run: the views go back from its last level to the session's tensor.
    if (showing_snapshot_) setTensorSession(session_);
  } else {
    TensorSession s;
    s.tensor = outcome->run.result.tensor;
    DescribeSource(*acquisition_, &s);
    s.method = core::MethodName(outcome->run.method);
    s.suspect = core::SuspectReason(outcome->run.result,
                                    outcome->validation.captures > 0 ? &outcome->validation : nullptr);
    setTensorSession(s);
  }
  // The validation tab lists the run's own validation captures (after the tensor: they go with
  // it), or says why it has none.
  validation_->setRunValidation(outcome);
}

void MainWindow::onLevelSnapshot(int level,
                                 std::shared_ptr<const core::HierarchicalTensor> tensor) {
  if (!tensor || !acquisition_->running()) return;
  TensorSession s;
  s.tensor = tensor;
  DescribeSource(*acquisition_, &s);
  const ViewLayout layout = layoutFor(s);
  relight_->setTensor(tensor, layout);
  hierarchy_->setTensor(tensor);
  showing_snapshot_ = true;
  const core::TensorCounts c = tensor->counts();
  tensor_label_->setText(
      tr("acquiring · after level %1: %2 rank-1, %3 empty, %4 pixel leaves, %5 unresolved")
          .arg(level)
          .arg(c.rank1)
          .arg(c.empty)
          .arg(c.pixel)
          .arg(c.unresolved));
}

ViewLayout MainWindow::layoutFor(const TensorSession& s) const {
  if (!s.tensor) return ViewLayout{};
  const int w = s.tensor->width(), h = s.tensor->height();
  if (tiles_action_ && tiles_action_->isChecked() && w >= 3 && h >= 3)
    return ViewLayout::Grid3x3(w, h);
  if (s.spec_known && s.spec.kind == SourceKind::kScene)
    return ViewLayout::ForScene(s.spec.scene, w, h);
  return ViewLayout::Single(w, h);
}

void MainWindow::setTensorSession(const TensorSession& s) {
  const bool lightfield =
      s.spec_known && s.spec.kind == SourceKind::kScene && s.spec.scene == "lightfield-3x3";
  if (lightfield && tiles_action_ && !tiles_action_->isChecked()) {
    const QSignalBlocker block(tiles_action_);
    tiles_action_->setChecked(true);
  }
  session_ = s;
  showing_snapshot_ = false;
  const ViewLayout layout = layoutFor(s);
  relight_->setTensor(s.tensor, layout);
  hierarchy_->setTensor(s.tensor);
  validation_->setTensor(s.tensor, layout);
  updateTitle();
}

void MainWindow::updateTitle() {
  QString what = tr("no tensor");
  if (session_.tensor) {
    const core::TensorCounts c = session_.tensor->counts();
    what = tr("%1x%2 tensor \u00b7 %3 rank-1, %4 empty, %5 pixel leaves \u00b7 %6 MB")
               .arg(session_.tensor->width())
               .arg(session_.tensor->height())
               .arg(c.rank1)
               .arg(c.empty)
               .arg(c.pixel)
               .arg(double(session_.tensor->storage_bytes()) / (1024.0 * 1024.0), 0, 'f', 2);
    if (!session_.file.empty())
      what +=
          QStringLiteral(" \u00b7 ") + QFileInfo(QString::fromStdString(session_.file)).fileName();
    if (!session_.suspect.empty()) what += tr(" \u00b7 SUSPECT");
  }
  tensor_label_->setText(what);
  tensor_label_->setToolTip(session_.suspect.empty()
                                ? QString()
                                : tr("Suspect tensor: %1").arg(QString::fromStdString(session_.suspect)));
  const QString scene =
      session_.spec_known ? QString::fromStdString(session_.spec.Label()) : QString();
  setWindowTitle(
      scene.isEmpty()
          ? tr("symphoto")
          : tr("symphoto \u2014 %1 \u00b7 %2").arg(scene, QString::fromStdString(session_.method)));
}

void MainWindow::openTensor(const QString& path) {
  showStatus(tr("Reading %1\u2026").arg(path));
  io_worker_.Submit([this, path](uint64_t) {
    auto s = std::make_shared<TensorSession>();
    QString error;
    try {
      *s = ReadTensorSession(path);
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    PostTo(this, [this, s, error, path] {
      if (!error.isEmpty()) {
        // The views keep the tensor they show; the box names the file and the fault.
        showStatus(tr("Cannot open the tensor: %1").arg(error));
        const QString kept =
            session_.tensor ? tr("The tensor shown before (%1) is kept.")
                                  .arg(session_.file.empty()
                                           ? tr("%1x%2, not from a file")
                                                 .arg(session_.tensor->width())
                                                 .arg(session_.tensor->height())
                                           : QString::fromStdString(session_.file))
                            : tr("No tensor is open.");
        ShowFileWarning(this, tr("Cannot open the tensor"),
                        tr("Cannot open %1:\n\n%2\n\n%3").arg(path, error, kept));
        emit tensorFailed(error);
        return;
      }
      // Measure against the scene the tensor came from, so validation compares like with like.
      if (s->spec_known && !acquisition_->running() && s->spec.width == s->tensor->width() &&
          s->spec.height == s->tensor->height())
        acquisition_->setSourceSpec(s->spec);
      setTensorSession(*s);
      if (settings_) settings_->setValue(QStringLiteral("session/tensor"), path);
      showStatus(s->suspect.empty() ? tr("Opened %1").arg(path)
                                    : tr("Opened %1, a SUSPECT tensor: %2")
                                          .arg(path, QString::fromStdString(s->suspect)));
      emit tensorLoaded(path);
    });
  });
}

void MainWindow::saveTensor(const QString& path) {
  if (!session_.tensor) return;
  TensorSession s = session_;
  showStatus(tr("Writing %1\u2026").arg(path));
  io_worker_.Submit([this, s, path](uint64_t) {
    QString error;
    try {
      WriteTensorSession(path, s);
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    PostTo(this, [this, error, path, s] {
      if (!error.isEmpty()) {
        showStatus(tr("Cannot save the tensor: %1").arg(error));
        emit tensorFailed(error);
        return;
      }
      if (session_.tensor == s.tensor) session_.file = path.toStdString();
      if (settings_) settings_->setValue(QStringLiteral("session/tensor"), path);
      updateTitle();
      showStatus(tr("Saved %1").arg(path));
      emit tensorSaved(path);
    });
  });
}

void MainWindow::showStatus(const QString& message) { statusBar()->showMessage(message, 15000); }

void MainWindow::offerInterruptedRuns() {
  const QString line = OfferInterruptedRuns(this, acquisition_, devices_, false);
  if (!line.isEmpty()) showStatus(line);
}

void MainWindow::showEvent(QShowEvent* event) {
  QMainWindow::showEvent(event);
  if (!shown_) fitToScreen();
  shown_ = true;
}

void MainWindow::fitToScreen() {
  const QScreen* s = screen();
  if (!s) return;
  const QRect available = s->availableGeometry();
  const QSize frame = frameGeometry().size() - geometry().size();  // the window manager's
  const QSize inside = (available.size() - frame).expandedTo(minimumSize());
  if (width() > inside.width() || height() > inside.height()) resize(size().boundedTo(inside));
  QRect f = frameGeometry();
  if (f.right() > available.right()) f.moveRight(available.right());
  if (f.bottom() > available.bottom()) f.moveBottom(available.bottom());
  if (f.left() < available.left()) f.moveLeft(available.left());
  if (f.top() < available.top()) f.moveTop(available.top());
  if (f.topLeft() != frameGeometry().topLeft()) move(f.topLeft());
}

}  // namespace sp::ui
