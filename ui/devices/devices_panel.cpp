#include "ui/devices/devices_panel.h"

#include <QGuiApplication>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <exception>

#include "ui/common/metatypes.h"

#if defined(SP_UI_HAVE_HW)
#include "hw/camera/camera.h"
#endif

namespace sp::ui {

DevicesPanel::DevicesPanel(QWidget* parent) : QWidget(parent) {
  auto* root = new QVBoxLayout(this);
  root->setContentsMargins(6, 6, 6, 6);
  tree_ = new QTreeWidget(this);
  tree_->setColumnCount(2);
  tree_->setHeaderLabels({tr("Device"), tr("Details")});
  tree_->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  tree_->setRootIsDecorated(true);
  tree_->setAlternatingRowColors(true);
  root->addWidget(tree_, 1);
  note_ = new QLabel(this);
  note_->setWordWrap(true);
  root->addWidget(note_);
  connect(tree_, &QTreeWidget::itemChanged, this, [this](QTreeWidgetItem* item, int column) {
    if (column != 0 || item->parent() != projectors_ || item->checkState(0) != Qt::Checked) return;
    setProjectorScreen(item->data(0, Qt::UserRole).toString());
  });
  connect(qApp, &QGuiApplication::screenAdded, this, &DevicesPanel::refresh);
  connect(qApp, &QGuiApplication::screenRemoved, this, &DevicesPanel::refresh);
  auto* rescan_button = new QPushButton(tr("Rescan cameras"), this);
  rescan_button->setToolTip(tr("Look for GigE Vision and USB3 Vision cameras again"));
  connect(rescan_button, &QPushButton::clicked, this, &DevicesPanel::rescan);
  root->addWidget(rescan_button, 0, Qt::AlignLeft);
  refresh();
  rescan();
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
      for (const hw::CameraInfo& c : hw::ListCameras()) {
        if (c.backend == "virtual") continue;  // the virtual lab camera is listed already
        FoundCamera f;
        f.name = QString::fromStdString(c.vendor + " " + c.model);
        f.detail = QString::fromStdString(
            c.backend + (c.serial.empty() ? std::string() : ", serial " + c.serial));
        f.id = QString::fromStdString(c.id);
        found.push_back(f);
      }
      if (found.empty()) note = tr("No hardware camera found (Aravis: GigE Vision, USB3 Vision).");
    } catch (const std::exception& e) {
      note = tr("Camera discovery failed: %1").arg(QString::fromStdString(e.what()));
    }
    PostTo(this, [this, found, note] {
      scanning_ = false;
      found_ = found;
      scan_note_ = note;
      refresh();
    });
  });
#else
  scan_note_ = tr("Hardware cameras: the hardware layer is not part of this build.");
  refresh();
#endif
}

void DevicesPanel::setCameraModel(const core::CameraModelOptions& camera) {
  camera_ = camera;
  refresh();
}

int DevicesPanel::cameraCount() const { return 1 + int(found_.size()); }
int DevicesPanel::screenCount() const { return projectors_ ? projectors_->childCount() - 1 : 0; }

void DevicesPanel::setProjectorScreen(const QString& name) {
  if (name == projector_) return;
  projector_ = name;
  refresh();
  emit projectorScreenChanged(name);
}

void DevicesPanel::refresh() {
  const QSignalBlocker block(tree_);
  tree_->clear();
  cameras_ = new QTreeWidgetItem(tree_, {tr("Cameras")});
  auto* lab = new QTreeWidgetItem(cameras_, {tr("Virtual lab camera"), tr("simulated, coaxial")});
  lab->setToolTip(0, tr("The simulated camera of the virtual lab, coaxial with its projector"));
  const core::CameraModelOptions& c = camera_;
  auto row = [lab](const QString& key, const QString& value) {
    auto* item = new QTreeWidgetItem(lab, {key, value});
    item->setToolTip(1, value);
  };
  row(tr("ADC"), tr("%1 bit, %2 e\u207b/DN").arg(c.bits).arg(c.gain_e_per_dn));
  row(tr("Full well"), tr("%1 e\u207b").arg(c.full_well_e));
  row(tr("Read noise"), tr("%1 e\u207b").arg(c.read_noise_e));
  row(tr("Bracket"), tr("%1 exposures, %2 stops apart").arg(c.max_exposures).arg(c.bracket_stops));
  row(tr("Base exposure"), tr("%1 ms").arg(c.base_exposure_us / 1000));
  row(tr("HDR image"), tr("%1 s, full bracket").arg(c.FullBracketSeconds(), 0, 'f', 2));
  row(tr("Colour"), c.bayer ? tr("RGGB mosaic") : tr("three-channel"));
  for (const FoundCamera& f : found_) {
    auto* item = new QTreeWidgetItem(cameras_, {f.name, f.detail});
    item->setToolTip(0, f.id);
    item->setToolTip(1, f.detail);
  }
  if (!scan_note_.isEmpty()) {
    auto* note = new QTreeWidgetItem(cameras_, {scan_note_});
    note->setForeground(0, palette().brush(QPalette::PlaceholderText));
    note->setFirstColumnSpanned(true);
  }

  projectors_ = new QTreeWidgetItem(tree_, {tr("Projector output")});
  auto* vp = new QTreeWidgetItem(
      projectors_,
      {tr("Virtual lab projector"), tr("black level %1 %").arg(100 * c.projector_black_level)});
  vp->setToolTip(0, tr("The simulated projector, coaxial with the camera"));
  vp->setData(0, Qt::UserRole, QStringLiteral("virtual"));
  vp->setFlags(vp->flags() | Qt::ItemIsUserCheckable);
  vp->setCheckState(0, projector_ == QLatin1String("virtual") ? Qt::Checked : Qt::Unchecked);
  const QList<QScreen*> screens = QGuiApplication::screens();
  for (int k = 0; k < screens.size(); ++k) {
    QScreen* s = screens[k];
    const QRect g = s->geometry();
    const QString name =
        s->name().isEmpty() ? tr("Screen %1").arg(k + 1) : tr("Screen %1 \u00b7 %2").arg(k + 1).arg(s->name());
    auto* item = new QTreeWidgetItem(projectors_, {name, tr("%1 \u00d7 %2, %3 Hz")
                                                             .arg(g.width())
                                                             .arg(g.height())
                                                             .arg(s->refreshRate(), 0, 'f', 0)});
    item->setToolTip(1, tr("%1 \u00d7 %2 at (%3, %4), %5 Hz %6 %7")
                            .arg(g.width())
                            .arg(g.height())
                            .arg(g.x())
                            .arg(g.y())
                            .arg(s->refreshRate(), 0, 'f', 1)
                            .arg(s->manufacturer(), s->model()));
    item->setData(0, Qt::UserRole, s->name());
    item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
    item->setCheckState(0, projector_ == s->name() ? Qt::Checked : Qt::Unchecked);
  }
  tree_->expandAll();
  note_->setText(
      tr("Acquisitions run on the virtual lab: its camera and projector simulate the coaxial rig. "
         "The checked screen is where a hardware projector's patterns will be shown."));
}

void DevicesPanel::loadSettings(QSettings& s) {
  projector_ =
      s.value(QStringLiteral("devices/projector_screen"), QStringLiteral("virtual")).toString();
  refresh();
}

void DevicesPanel::saveSettings(QSettings& s) const {
  s.setValue(QStringLiteral("devices/projector_screen"), projector_);
}

}  // namespace sp::ui
