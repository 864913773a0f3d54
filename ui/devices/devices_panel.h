#pragma once

#include <QString>
#include <QWidget>
#include <vector>

#include "core/lab/camera_model.h"
#include "ui/common/job_worker.h"

QT_BEGIN_NAMESPACE
class QLabel;
class QSettings;
class QTreeWidget;
class QTreeWidgetItem;
QT_END_NAMESPACE

namespace sp::ui {

// The devices panel: the cameras (the virtual lab's simulated camera, with its sensor and HDR
// bracket, and the cameras the hardware layer finds: Aravis GigE Vision and USB3 devices,
// discovered on a worker thread) and the projector: the virtual lab's, or a screen of this
// computer chosen as the projector's output (QGuiApplication::screens(), refreshed when screens
// come and go). The chosen screen is kept in QSettings.
//
// GUI thread only.
class DevicesPanel : public QWidget {
  Q_OBJECT

 public:
  explicit DevicesPanel(QWidget* parent = nullptr);

  void setCameraModel(const core::CameraModelOptions& camera);
  // The chosen projector output: "virtual" or a screen name.
  QString projectorScreen() const { return projector_; }
  void setProjectorScreen(const QString& name);
  // Cameras listed: the virtual lab's and those found by the last scan.
  int cameraCount() const;
  // True while the hardware scan runs.
  bool scanning() const { return scanning_; }
  int screenCount() const;
  void loadSettings(QSettings& settings);
  void saveSettings(QSettings& settings) const;

 signals:
  void projectorScreenChanged(const QString& name);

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
  QTreeWidget* tree_ = nullptr;
  QLabel* note_ = nullptr;
  QTreeWidgetItem* cameras_ = nullptr;
  QTreeWidgetItem* projectors_ = nullptr;
  core::CameraModelOptions camera_;
  QString projector_ = QStringLiteral("virtual");
  std::vector<FoundCamera> found_;
  QString scan_note_;
  bool scanning_ = false;
  JobWorker scanner_;  // last: joined first
};

}  // namespace sp::ui
