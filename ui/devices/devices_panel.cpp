#include "ui/devices/devices_panel.h"

#include <QCheckBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QStandardItemModel>
#include <QTreeView>
#include <QVBoxLayout>
#include <cmath>
#include <exception>

#include "core/calib/calibration_file.h"
#include "ui/common/file_warning.h"
#include "ui/common/metatypes.h"

#if defined(SP_UI_HAVE_HW)
#include "hw/camera/camera.h"
#endif

namespace sp::ui {

namespace {

constexpr int kIdRole = Qt::UserRole;
constexpr int kKindRole = Qt::UserRole + 1;  // what a checkable row chooses
enum RowKind { kCameraRow = 1, kProjectorRow = 2 };

// A row of two read-only cells under `parent`; returns the first.
QStandardItem* AddRow(QStandardItem* parent, const QString& name, const QString& detail = {}) {
  auto* a = new QStandardItem(name);
  auto* b = new QStandardItem(detail);
  a->setEditable(false);
  b->setEditable(false);
  b->setToolTip(detail);
  parent->appendRow({a, b});
  return a;
}

void MakeChoice(QStandardItem* item, RowKind kind, const QString& id, bool checked) {
  item->setData(id, kIdRole);
  item->setData(int(kind), kKindRole);
  item->setCheckable(true);
  item->setCheckState(checked ? Qt::Checked : Qt::Unchecked);
}

}  // namespace

DevicesPanel::DevicesPanel(QWidget* parent) : QWidget(parent) {
  qRegisterMetaType<DeviceChoice>();
  auto* root = new QVBoxLayout(this);
  root->setContentsMargins(6, 6, 6, 6);
  model_ = new QStandardItemModel(this);
  model_->setHorizontalHeaderLabels({tr("Device"), tr("Details")});
  tree_ = new QTreeView(this);
  tree_->setModel(model_);
  tree_->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  tree_->setRootIsDecorated(true);
  tree_->setAlternatingRowColors(true);
  tree_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  root->addWidget(tree_, 1);
  note_ = new QLabel(this);
  note_->setWordWrap(true);
  root->addWidget(note_);
  connect(model_, &QStandardItemModel::itemChanged, this, &DevicesPanel::onItemChanged);
  connect(qApp, &QGuiApplication::screenAdded, this, &DevicesPanel::refresh);
  connect(qApp, &QGuiApplication::screenRemoved, this, &DevicesPanel::refresh);
  auto* rescan_button = new QPushButton(tr("Rescan cameras"), this);
  rescan_button->setToolTip(tr("Look for GigE Vision and USB3 Vision cameras again"));
  connect(rescan_button, &QPushButton::clicked, this, &DevicesPanel::rescan);
  auto* use_calibration = new QPushButton(tr("Use calibration\u2026"), this);
  use_calibration->setToolTip(
      tr("Acquire on the devices in the ray space of a calibration file (the wizard's or "
         "symphoto-cli calibrate's)"));
  connect(use_calibration, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Calibration of the rig"),
                                                      choice_.calibration,
                                                      tr("Calibration (*.json)"));
    if (!path.isEmpty()) useCalibration(path);
  });
  uncalibrated_ = new QPushButton(tr("Uncalibrated"), this);
  uncalibrated_->setToolTip(tr("Acquire without a calibration: ray (x, y) is projector pixel "
                               "(x, y) and camera pixel (x, y)"));
  connect(uncalibrated_, &QPushButton::clicked, this, [this] { setCalibration(QString()); });
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(rescan_button);
  buttons->addWidget(use_calibration);
  buttons->addWidget(uncalibrated_);
  buttons->addStretch(1);
  root->addLayout(buttons);
  repeats_ = new QCheckBox(tr("Measure the camera's noise on every capture (4 repeats)"), this);
  repeats_->setToolTip(
      tr("For an uncalibrated camera whose noise is not measured: each pattern's HDR image is "
         "taken 4 times, their mean is the capture and their spread its noise (4 times the "
         "exposures). Calibrating the rig measures the noise once instead."));
  connect(repeats_, &QCheckBox::toggled, this, [this](bool on) {
    if (refreshing_) return;
    choice_.noise_repeats = on ? kNoiseRepeats : 0;
    emit choiceChanged(choice_);
  });
  root->addWidget(repeats_);
  refresh();
  rescan();
}

void DevicesPanel::onItemChanged(QStandardItem* item) {
  if (refreshing_ || item->column() != 0 || item->checkState() != Qt::Checked) return;
  const QString id = item->data(kIdRole).toString();
  switch (item->data(kKindRole).toInt()) {
    case kCameraRow:
      // Deferred: the model is being changed right now, and refresh() rebuilds it.
      QMetaObject::invokeMethod(
          this, [this, id] { setCameraId(id); }, Qt::QueuedConnection);
      break;
    case kProjectorRow:
      QMetaObject::invokeMethod(
          this, [this, id] { setProjectorScreen(id); }, Qt::QueuedConnection);
      break;
    default:
      break;
  }
}

void DevicesPanel::rescan() {
#if defined(SP_UI_HAVE_HW)
  if (scanning_) return;
  scanning_ = true;
  scan_note_ = tr("Looking for cameras\u2026");
  refresh();
  // Discovery can take a second: on the scanner's thread (always the same one, as the
  // hardware layer asks), never on the GUI's.
  scanner_.Submit([this](uint64_t) {
    std::vector<FoundCamera> found;
    QString note;
    try {
      int hardware = 0;
      for (const hw::CameraInfo& c : hw::ListCameras()) {
        FoundCamera f;
        f.id = QString::fromStdString(c.id);
        if (c.backend == "virtual") {
          f.name = tr("Virtual camera (rig)");
          f.detail = tr("hardware layer's simulated camera and projector (%1)")
                         .arg(QString::fromStdString(c.model));
        } else {
          f.name = QString::fromStdString(c.vendor + " " + c.model);
          f.detail = QString::fromStdString(
              c.backend + (c.serial.empty() ? std::string() : ", serial " + c.serial));
          ++hardware;
        }
        found.push_back(f);
      }
      if (hardware == 0) note = tr("No hardware camera found (Aravis: GigE Vision, USB3 Vision).");
    } catch (const std::exception& e) {
      note = tr("Camera discovery failed: %1").arg(QString::fromStdString(e.what()));
    }
    PostTo(this, [this, found, note] {
      scanning_ = false;
      found_ = found;
      scan_note_ = note;
      refresh();
      emit scanFinished();
    });
  });
#else
  scan_note_ = tr("Hardware cameras: the hardware layer is not part of this build.");
  refresh();
  emit scanFinished();
#endif
}

void DevicesPanel::setCameraModel(const core::CameraModelOptions& camera) {
  camera_ = camera;
  refresh();
}

int DevicesPanel::cameraCount() const { return 1 + int(found_.size()); }
int DevicesPanel::screenCount() const { return projectors_ ? projectors_->rowCount() - 1 : 0; }

void DevicesPanel::setProjectorScreen(const QString& name) {
  if (name == choice_.screen) return;
  choice_.screen = name;
  refresh();
  emit projectorScreenChanged(name);
  emit choiceChanged(choice_);
}

void DevicesPanel::setCameraId(const QString& id) {
  if (id.isEmpty() || id == choice_.camera) return;
  choice_.camera = id;
  refresh();
  emit choiceChanged(choice_);
}

bool DevicesPanel::useCalibration(const QString& path) {
  try {
    (void)core::ReadCalibration(path.toStdString());
  } catch (const std::exception& e) {
    const QString kept = choice_.calibration.isEmpty()
                             ? tr("Acquisitions on the devices stay uncalibrated.")
                             : tr("Acquisitions on the devices keep the calibration %1.").arg(choice_.calibration);
    ShowFileWarning(this, tr("Cannot use the calibration"),
                    tr("Cannot use %1 as the calibration of the rig:\n\n%2\n\n%3")
                        .arg(path, QString::fromStdString(e.what()), kept));
    return false;
  }
  setCalibration(path);
  return true;
}

void DevicesPanel::setExposure(double exposure_us) {
  if (!std::isfinite(exposure_us) || exposure_us < 0) return;
  if (exposure_us == choice_.exposure_us) return;
  choice_.exposure_us = exposure_us;
  emit choiceChanged(choice_);
}

void DevicesPanel::setCalibration(const QString& path) {
  if (path == choice_.calibration) return;
  choice_.calibration = path;
  refresh();
  emit choiceChanged(choice_);
}

void DevicesPanel::refresh() {
  refreshing_ = true;
  model_->removeRows(0, model_->rowCount());
  QStandardItem* root = model_->invisibleRootItem();
  cameras_ = AddRow(root, tr("Cameras"));
  QStandardItem* lab = AddRow(cameras_, tr("Virtual lab camera"), tr("simulated, coaxial"));
  lab->setToolTip(tr("The simulated camera of the virtual lab, coaxial with its projector"));
  MakeChoice(lab, kCameraRow, QString::fromLatin1(DeviceChoice::kLabCamera), choice_.virtual_lab());
  const core::CameraModelOptions& c = camera_;
  AddRow(lab, tr("ADC"), tr("%1 bit, %2 e\u207b/DN").arg(c.bits).arg(c.gain_e_per_dn));
  AddRow(lab, tr("Full well"), tr("%1 e\u207b").arg(c.full_well_e));
  AddRow(lab, tr("Read noise"), tr("%1 e\u207b").arg(c.read_noise_e));
  AddRow(lab, tr("Bracket"),
         tr("%1 exposures, %2 stops apart").arg(c.max_exposures).arg(c.bracket_stops));
  AddRow(lab, tr("Base exposure"), tr("%1 ms").arg(c.base_exposure_us / 1000));
  AddRow(lab, tr("HDR image"), tr("%1 s, full bracket").arg(c.FullBracketSeconds(), 0, 'f', 2));
  AddRow(lab, tr("Colour"), c.bayer ? tr("RGGB mosaic") : tr("three-channel"));
  bool chosen_listed = choice_.virtual_lab();
  for (const FoundCamera& f : found_) {
    QStandardItem* item = AddRow(cameras_, f.name, f.detail);
    item->setToolTip(f.id);
    MakeChoice(item, kCameraRow, f.id, f.id == choice_.camera);
    chosen_listed = chosen_listed || f.id == choice_.camera;
  }
  if (!chosen_listed) {
    QStandardItem* item =
        AddRow(cameras_, choice_.camera, scanning_ ? tr("looking for it\u2026") : tr("not found"));
    MakeChoice(item, kCameraRow, choice_.camera, true);
  }

  projectors_ = AddRow(root, tr("Projector output"));
  QStandardItem* vp = AddRow(projectors_, tr("Virtual lab projector"),
                             tr("black level %1 %").arg(100 * c.projector_black_level));
  vp->setToolTip(tr("The simulated projector, coaxial with the camera"));
  MakeChoice(vp, kProjectorRow, QStringLiteral("virtual"),
             choice_.screen == QLatin1String("virtual"));
  const QList<QScreen*> screens = QGuiApplication::screens();
  for (int k = 0; k < screens.size(); ++k) {
    QScreen* s = screens[k];
    const QRect g = s->geometry();
    const QString name = s->name().isEmpty() ? tr("Screen %1").arg(k + 1)
                                             : tr("Screen %1 \u00b7 %2").arg(k + 1).arg(s->name());
    QStandardItem* item = AddRow(
        projectors_, name,
        tr("%1 \u00d7 %2, %3 Hz").arg(g.width()).arg(g.height()).arg(s->refreshRate(), 0, 'f', 0));
    item->setToolTip(tr("%1 \u00d7 %2 at (%3, %4), %5 Hz %6 %7")
                         .arg(g.width())
                         .arg(g.height())
                         .arg(g.x())
                         .arg(g.y())
                         .arg(s->refreshRate(), 0, 'f', 1)
                         .arg(s->manufacturer(), s->model()));
    // The screen by name, which survives a change of order; by index where names repeat
    // (a virtual X server calls every screen 'screen').
    int same_name = 0;
    for (QScreen* o : screens) same_name += o->name() == s->name() ? 1 : 0;
    const QString id = same_name > 1 ? QString::number(k) : s->name();
    MakeChoice(item, kProjectorRow, id, choice_.screen == id);
  }
  QStandardItem* calibration = AddRow(root, tr("Calibration"));
  if (choice_.calibration.isEmpty())
    AddRow(calibration, tr("none"),
           tr("uncalibrated: ray (x, y) is projector pixel (x, y) and camera pixel (x, y)"));
  else
    AddRow(calibration, QFileInfo(choice_.calibration).fileName(), choice_.calibration);
  uncalibrated_->setEnabled(!choice_.calibration.isEmpty());
  repeats_->setChecked(choice_.noise_repeats > 0);
  repeats_->setEnabled(!choice_.virtual_lab() && choice_.calibration.isEmpty());
  tree_->expandAll();
  refreshing_ = false;
  QString text;
  const bool simulated_rig = choice_.camera == QLatin1String("virtual") ||
                             choice_.camera.startsWith(QLatin1String("virtual:"));
  const QString ray_space =
      choice_.calibration.isEmpty()
          ? tr("uncalibrated: ray (x, y) is projector pixel (x, y) and camera pixel (x, y)")
          : tr("in the ray space of the calibration %1")
                .arg(QFileInfo(choice_.calibration).fileName());
  if (choice_.virtual_lab() && !choice_.calibration.isEmpty())
    text = tr("Acquisitions run on the virtual lab; lightfield-3x3 is measured through its "
              "mirror-array rig %1. Check another camera to acquire through the hardware rig.")
               .arg(ray_space);
  else if (choice_.virtual_lab())
    text =
        tr("Acquisitions run on the virtual lab: its camera and projector simulate the "
           "coaxial rig. Check another camera to acquire through the hardware rig.");
  else if (simulated_rig)
    text = tr("Acquisitions run through the hardware rig on its virtual camera, which "
              "brings its own simulated projector (%1).")
               .arg(ray_space);
  else if (choice_.screen == QLatin1String("virtual"))
    text =
        tr("Check the screen the projector is connected to: a hardware camera cannot "
           "see the virtual lab's projector.");
  else
    text = tr("Acquisitions run through the hardware rig: camera %1, patterns shown "
              "full-screen on %2 (%3).")
               .arg(choice_.camera, choice_.screen, ray_space);
  // The scan's outcome first: what was (not) found, or that it is still looking.
  note_->setText(scan_note_.isEmpty() ? text : scan_note_ + QStringLiteral("\n") + text);
}

void DevicesPanel::loadSettings(QSettings& s) {
  choice_.screen =
      s.value(QStringLiteral("devices/projector_screen"), QStringLiteral("virtual")).toString();
  choice_.camera =
      s.value(QStringLiteral("devices/camera"), QString::fromLatin1(DeviceChoice::kLabCamera))
          .toString();
  if (choice_.camera.isEmpty()) choice_.camera = QString::fromLatin1(DeviceChoice::kLabCamera);
  choice_.calibration = s.value(QStringLiteral("devices/calibration")).toString();
  choice_.noise_repeats = s.value(QStringLiteral("devices/noise_repeats"), 0).toInt() > 0 ? kNoiseRepeats : 0;
  const double exposure = s.value(QStringLiteral("devices/exposure_us"), 0.0).toDouble();
  choice_.exposure_us = std::isfinite(exposure) && exposure > 0 ? exposure : 0;
  refresh();
  emit choiceChanged(choice_);
}

void DevicesPanel::saveSettings(QSettings& s) const {
  s.setValue(QStringLiteral("devices/projector_screen"), choice_.screen);
  s.setValue(QStringLiteral("devices/camera"), choice_.camera);
  s.setValue(QStringLiteral("devices/calibration"), choice_.calibration);
  s.setValue(QStringLiteral("devices/noise_repeats"), choice_.noise_repeats);
  s.setValue(QStringLiteral("devices/exposure_us"), choice_.exposure_us);
}

}  // namespace sp::ui
