#pragma once

#include <QString>
#include <QWidget>
#include <vector>

#include "core/sensor/camera_model.h"
#include "ui/common/job_worker.h"
#include "ui/devices/device_choice.h"

QT_BEGIN_NAMESPACE
class QLabel;
class QCheckBox;
class QPushButton;
class QSettings;
class QStandardItem;
class QStandardItemModel;
class QTreeView;
QT_END_NAMESPACE

namespace sp::ui {

// The devices panel: the cameras (the virtual lab's simulated camera, with its sensor and HDR
// bracket, and the cameras the hardware layer finds: Aravis GigE Vision and USB3 devices, and
// its own virtual camera, which goes through the rig as a hardware camera does; discovered on a
// worker thread) and the projector: the virtual lab's, or a screen of this computer chosen as
// the projector's output (QGuiApplication::screens(), refreshed when screens come and go). One
// camera and one projector are checked; acquisitions use them (DeviceChoice): the virtual lab
// when its camera is checked, else a hw::Rig over the chosen camera and screen, uncalibrated or
// in the ray space of a chosen calibration file. The choice is kept in QSettings.
//
// GUI thread only.
class DevicesPanel : public QWidget {
  Q_OBJECT

 public:
  explicit DevicesPanel(QWidget* parent = nullptr);

  void setCameraModel(const core::CameraModelOptions& camera);
  // The chosen projector output: "virtual" or a screen name.
  QString projectorScreen() const { return choice_.screen; }
  void setProjectorScreen(const QString& name);
  // The chosen camera: DeviceChoice::kLabCamera or a hardware layer id ("virtual", an Aravis
  // id). An id not found by the last scan is kept (and listed as not found).
  QString cameraId() const { return choice_.camera; }
  void setCameraId(const QString& id);
  const DeviceChoice& choice() const { return choice_; }
  // The calibration acquisitions on the devices use (empty: uncalibrated); "Use calibration…"
  // and "Uncalibrated" set it, and so does the wizard when it writes one for these devices.
  QString calibration() const { return choice_.calibration; }
  void setCalibration(const QString& path);
  // The base exposure of acquisitions on uncalibrated hardware rigs (DeviceChoice::exposure_us;
  // the live preview's, when the user takes it from there); 0: the rig's default.
  void setExposure(double exposure_us);
  // What "Use calibration…" does with the file chosen: reads it (core::ReadCalibration) and
  // sets it when it is a calibration; when it cannot be read (missing, not JSON, a wrong or
  // missing field, a damaged map) the calibration in use is kept, a warning box
  // (ShowFileWarning) names the file and the fault, and false is returned. Reads on the GUI
  // thread: a calibration file is small (JSON, maps of the rays).
  bool useCalibration(const QString& path);
  // Cameras listed: the virtual lab's and those found by the last scan.
  int cameraCount() const;
  // True while the hardware scan runs.
  bool scanning() const { return scanning_; }
  int screenCount() const;
  // The tree's model and view (for tests: QAbstractItemModelTester).
  QStandardItemModel* model() const { return model_; }
  QTreeView* tree() const { return tree_; }
  void loadSettings(QSettings& settings);
  void saveSettings(QSettings& settings) const;

 signals:
  void projectorScreenChanged(const QString& name);
  // The camera or the projector changed.
  void choiceChanged(const sp::ui::DeviceChoice& choice);
  // A hardware scan finished (cameraCount() is up to date).
  void scanFinished();

 public slots:
  void refresh();
  // Looks for hardware cameras again (in the background).
  void rescan();

 private:
  struct FoundCamera {
    QString name;
    QString detail;
    QString id;
  };
  void onItemChanged(QStandardItem* item);

  QTreeView* tree_ = nullptr;
  QStandardItemModel* model_ = nullptr;
  QLabel* note_ = nullptr;
  QPushButton* uncalibrated_ = nullptr;
  QCheckBox* repeats_ = nullptr;  // DeviceChoice::noise_repeats
  static constexpr int kNoiseRepeats = 4;
  QStandardItem* cameras_ = nullptr;
  QStandardItem* projectors_ = nullptr;
  core::CameraModelOptions camera_;
  DeviceChoice choice_;
  std::vector<FoundCamera> found_;
  QString scan_note_;
  bool scanning_ = false;
  bool refreshing_ = false;
  JobWorker scanner_;  // last: joined first
};

}  // namespace sp::ui
