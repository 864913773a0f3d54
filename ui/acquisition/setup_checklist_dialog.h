#pragma once

#include <QDialog>
#include <array>

#include "ui/acquisition/setup_checklist.h"

QT_BEGIN_NAMESPACE
class QLabel;
class QPushButton;
QT_END_NAMESPACE

namespace sp::ui {

// The set-up checklist as the acquisition panel shows it before a capture on devices: each
// item's verdict (passed, failed, does not apply, not checked) with its numbers and a Redo
// button, and Run (every item), Start anyway (Start once every item passed) and Cancel (stops
// a checklist that runs, else closes). Non-modal; it only shows, the panel acts on its signals.
//
//   SetupChecklistDialog d(panel);
//   d.showState(runner.result(), runner.running(), tr("camera 'virtual', 16 x 16 rays"));
//   d.show();
//
// GUI thread only.
class SetupChecklistDialog : public QDialog {
  Q_OBJECT

 public:
  explicit SetupChecklistDialog(QWidget* parent = nullptr);

  // Shows `result` (for the devices of `what`, a line naming them and the size and exposure);
  // while `running` the buttons that would start something are disabled and `busy` items say
  // they are being checked.
  void showState(const ChecklistResult& result, bool running, const QString& what);
  void setBusy(CheckItem item);
  // The item's verdict line as shown ("Passed", "Failed", ...) and its numbers.
  QString statusText(CheckItem item) const;
  QString summaryText(CheckItem item) const;

 signals:
  void runRequested();
  void itemRequested(int item);  // a CheckItem to redo on its own
  void startRequested();         // Start (anyway)
  void cancelRequested();

 private:
  struct Row {
    QLabel* status = nullptr;
    QLabel* summary = nullptr;
    QPushButton* redo = nullptr;
  };
  QLabel* intro_ = nullptr;
  std::array<Row, kCheckItems> rows_;
  QPushButton* run_ = nullptr;
  QPushButton* start_ = nullptr;
  QPushButton* cancel_ = nullptr;
  bool running_ = false;
};

}  // namespace sp::ui
