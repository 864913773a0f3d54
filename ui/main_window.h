#pragma once

#include <QMainWindow>
#include <QString>
#include <memory>

#include "ui/common/job_worker.h"
#include "ui/common/metatypes.h"
#include "ui/session/acquisition_source.h"
#include "ui/session/tensor_session.h"
#include "ui/session/acquisition_source.h"

QT_BEGIN_NAMESPACE
class QAction;
class QDockWidget;
class QLabel;
class QSettings;
class QTabWidget;
QT_END_NAMESPACE

namespace sp::ui {

class AcquisitionPanel;
class DevicesPanel;
class HierarchyView;
class PreviewPanel;
class RelightView;
class ValidationView;

// The lab GUI's main window: the relighting, hierarchy and validation views as tabs; docks
// for the acquisition panel, its per-level table and error chart, the live preview and the
// devices. Runs on the virtual lab by default. Window layout and the last session (scene,
// size, method, tolerance, last tensor file) are kept in the QSettings given.
//
//   QSettings settings("symphoto", "symphoto");
//   MainWindow w(&settings);
//   w.show();
//
// GUI thread only.
class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QSettings* settings, QWidget* parent = nullptr);
  ~MainWindow() override;

  AcquisitionPanel* acquisitionPanel() const { return acquisition_; }
  PreviewPanel* previewPanel() const { return preview_; }
  DevicesPanel* devicesPanel() const { return devices_; }
  RelightView* relightView() const { return relight_; }
  HierarchyView* hierarchyView() const { return hierarchy_; }
  ValidationView* validationView() const { return validation_; }
  QTabWidget* tabs() const { return tabs_; }
  QDockWidget* acquisitionDock() const { return acquisition_dock_; }
  QDockWidget* levelsDock() const { return levels_dock_; }
  QDockWidget* previewDock() const { return preview_dock_; }
  QDockWidget* devicesDock() const { return devices_dock_; }
  const TensorSession& session() const { return session_; }

  // Shows a tensor in every view.
  void setTensorSession(const TensorSession& session);
  // Reads a tensor file (and its session sidecar, TENSOR.session.json, when there is one) on a
  // worker thread; tensorLoaded() tells that it is shown. A tensor that cannot be read, or a
  // sidecar beside it that cannot (not JSON, not a symphoto session, a field of the wrong type),
  // keeps the tensor shown before: a warning box (ShowFileWarning) names the file and the
  // fault, and tensorFailed() is emitted.
  void openTensor(const QString& path);
  // Writes the current tensor and its sidecar on a worker thread.
  void saveTensor(const QString& path);
  // Writes the window layout and the session to the settings.
  void saveSettings();
  // Offers to resume the newest acquisition that did not finish, if there is one
  // (OfferInterruptedRuns); symphoto does this once it shows its window.
  void offerInterruptedRuns();

 signals:
  void tensorLoaded(const QString& path);
  void tensorSaved(const QString& path);
  void tensorFailed(const QString& message);

 protected:
  void closeEvent(QCloseEvent* event) override;
  // On the first show: the window fits its screen's available area (see fitToScreen).
  void showEvent(QShowEvent* event) override;

 private:
  void buildMenus();
  // Shrinks the window to its screen's available area, if it is larger, and moves it inside.
  void fitToScreen();
  void restoreSettings();
  void onSourceReady(std::shared_ptr<const AcquisitionSource> source);
  void onRunFinished(std::shared_ptr<const core::RunOutcome> outcome);
  // The running acquisition's tensor after a level: the relighting and hierarchy views follow.
  void onLevelSnapshot(int level, std::shared_ptr<const core::HierarchicalTensor> tensor);
  void showStatus(const QString& message);
  ViewLayout layoutFor(const TensorSession& s) const;
  void updateTitle();

  QSettings* settings_;
  TensorSession session_;
  std::shared_ptr<const AcquisitionSource> source_;

  QTabWidget* tabs_ = nullptr;
  AcquisitionPanel* acquisition_ = nullptr;
  PreviewPanel* preview_ = nullptr;
  DevicesPanel* devices_ = nullptr;
  RelightView* relight_ = nullptr;
  HierarchyView* hierarchy_ = nullptr;
  ValidationView* validation_ = nullptr;
  QDockWidget* acquisition_dock_ = nullptr;
  QDockWidget* levels_dock_ = nullptr;
  QDockWidget* preview_dock_ = nullptr;
  QDockWidget* devices_dock_ = nullptr;
  QLabel* tensor_label_ = nullptr;
  QAction* tiles_action_ = nullptr;
  QAction* open_action_ = nullptr;  // treat the ray image as 3 x 3 views
  QByteArray default_state_;
  bool showing_snapshot_ = false;  // the views show a running acquisition's level
  bool shown_ = false;             // shown once (fitted to its screen)

  JobWorker io_worker_;  // last: joined first
};

}  // namespace sp::ui
