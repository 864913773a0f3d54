#include "ui/acquisition/resume_offer.h"

#include <QDir>
#include <QInputDialog>
#include <QLocale>
#include <QMessageBox>
#include <QPushButton>
#include <QStringList>
#include <vector>

#include "ui/acquisition/acquisition_panel.h"
#include "ui/devices/devices_panel.h"
#include "ui/session/run_record.h"

namespace sp::ui {

namespace {

QString Describe(const InterruptedRun& run) {
  const QString started =
      run.record.started.isValid()
          ? QLocale().toString(run.record.started.toLocalTime(), QLocale::ShortFormat)
          : QObject::tr("at an unknown time");
  return QObject::tr("%1, started %2, %3 frames").arg(run.record.label, started).arg(run.frames);
}

}  // namespace

QString OfferInterruptedRuns(QWidget* parent, AcquisitionPanel* acquisition, DevicesPanel* devices,
                             bool asked) {
  const QString root = acquisition->sessionsRoot();
  QStringList problems;
  const std::vector<InterruptedRun> runs = FindInterruptedRuns(root, &problems);
  if (runs.empty()) {
    if (asked)
      QMessageBox::information(
          parent, QObject::tr("Resume an interrupted acquisition"),
          QObject::tr("No interrupted acquisition is kept in %1.%2")
              .arg(QDir::toNativeSeparators(root),
                   problems.isEmpty() ? QString() : QStringLiteral("\n\n") + problems.join('\n')));
    return problems.isEmpty() ? QString() : problems.join(QStringLiteral("; "));
  }
  if (acquisition->running()) {
    if (asked)
      QMessageBox::information(parent, QObject::tr("Resume an interrupted acquisition"),
                               QObject::tr("An acquisition is running; resume after it ends."));
    return QString();
  }
  size_t pick = 0;
  if (asked && runs.size() > 1) {
    QStringList items;
    for (const InterruptedRun& r : runs) items << Describe(r);
    bool ok = false;
    const QString chosen = QInputDialog::getItem(
        parent, QObject::tr("Resume an interrupted acquisition"),
        QObject::tr("Acquisitions that did not finish, newest first:"), items, 0, false, &ok);
    if (!ok) return QString();
    pick = size_t(std::max<qsizetype>(0, items.indexOf(chosen)));
  }
  const InterruptedRun& run = runs[pick];
  QMessageBox box(QMessageBox::Question, QObject::tr("Resume an interrupted acquisition"),
                  QObject::tr("An acquisition did not finish: %1.").arg(Describe(run)),
                  QMessageBox::NoButton, parent);
  box.setObjectName(QStringLiteral("resumeDialog"));
  QString more;
  if (!asked && runs.size() > 1)
    more = QObject::tr(" %1 more are listed under Acquisition \u25b8 Resume an interrupted "
                       "acquisition.")
               .arg(runs.size() - 1);
  box.setInformativeText(
      QObject::tr("Its session %1 keeps the frames captured. Resuming replays them and captures "
                  "the rest, to the result an uninterrupted run gives.%2")
          .arg(QDir::toNativeSeparators(run.directory), more));
  QPushButton* resume = box.addButton(QObject::tr("Resume"), QMessageBox::AcceptRole);
  resume->setObjectName(QStringLiteral("resumeButton"));
  QPushButton* discard =
      box.addButton(QObject::tr("Discard its captures"), QMessageBox::DestructiveRole);
  discard->setObjectName(QStringLiteral("discardButton"));
  box.addButton(QObject::tr("Not now"), QMessageBox::RejectRole);
  box.setDefaultButton(resume);
  box.exec();
  if (box.clickedButton() == resume) {
    const DeviceChoice& d = run.record.devices;
    if (devices) {
      devices->setCameraId(d.camera);
      devices->setProjectorScreen(d.screen);
      devices->setCalibration(d.calibration);
    }
    acquisition->resumeRun(run);
    return QObject::tr("Resuming %1").arg(run.record.label);
  }
  if (box.clickedButton() == discard) {
    QString error;
    if (!RemoveSession(run.directory, &error)) return error;
    return QObject::tr("Discarded the session %1").arg(QDir::toNativeSeparators(run.directory));
  }
  return QString();
}

}  // namespace sp::ui
