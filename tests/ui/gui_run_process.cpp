// The lab GUI's main window as a process of its own, driven as a user would, for the tests that
// kill it mid-run (tests/ui/test_gui_resume.cpp):
//
//   gui_run_process run SETTINGS.ini OUT.h5      starts an acquisition of a small virtual-lab
//                                                scene; when it ends, saves its tensor and quits
//   gui_run_process resume SETTINGS.ini OUT.h5   answers the offer to resume an interrupted
//                                                acquisition with "Resume", then the same
//
// The sessions go to the user's data directory ($XDG_DATA_HOME/symphoto/symphoto/sessions). Prints
// "session DIR" when the run starts and "finished replayed=N captured=M complete=0|1" when it
// ends; exits 0 once the tensor is saved, 1 on a failure.

#include <QApplication>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QTimer>
#include <cstdio>
#include <cstring>
#include <memory>

#include "ui/acquisition/acquisition_panel.h"
#include "ui/acquisition/acquisition_session.h"
#include "ui/main_window.h"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setApplicationName(QStringLiteral("symphoto"));
  QApplication::setOrganizationName(QStringLiteral("symphoto"));
  if (argc != 4 || (std::strcmp(argv[1], "run") != 0 && std::strcmp(argv[1], "resume") != 0)) {
    std::fprintf(stderr, "usage: gui_run_process run|resume SETTINGS.ini OUT.h5\n");
    return 2;
  }
  const bool resume = std::strcmp(argv[1], "resume") == 0;
  const QString out = QString::fromLocal8Bit(argv[3]);
  QSettings settings(QString::fromLocal8Bit(argv[2]), QSettings::IniFormat);
  sp::ui::MainWindow window(&settings);
  window.show();
  sp::ui::AcquisitionPanel* panel = window.acquisitionPanel();
  int code = 1;
  QObject::connect(panel->session(), &sp::ui::AcquisitionSession::started, &app, [panel] {
    std::printf("session %s\n", qPrintable(panel->sessionDirectory()));
    std::fflush(stdout);
  });
  QObject::connect(panel, &sp::ui::AcquisitionPanel::runFinished, &app,
                   [&](std::shared_ptr<const sp::core::RunOutcome> o) {
                     std::printf("finished replayed=%lld captured=%lld complete=%d\n",
                                 static_cast<long long>(o->session_replayed),
                                 static_cast<long long>(o->session_captured),
                                 o->error.empty() && !o->cancelled ? 1 : 0);
                     std::printf("%s\n", qPrintable(panel->sessionText()));
                     std::fflush(stdout);
                     if (!o->error.empty() || o->cancelled) {
                       std::fprintf(stderr, "the run did not finish: %s\n", o->error.c_str());
                       app.exit(1);
                       return;
                     }
                     window.saveTensor(out);  // as File > Save tensor does
                   });
  QObject::connect(&window, &sp::ui::MainWindow::tensorSaved, &app, [&] {
    code = 0;
    app.quit();
  });
  QObject::connect(&window, &sp::ui::MainWindow::tensorFailed, &app, [&](const QString& m) {
    std::fprintf(stderr, "%s\n", qPrintable(m));
    app.exit(1);
  });
  QTimer answer;  // the offer to resume is a modal box: press its Resume button
  if (resume) {
    QObject::connect(&answer, &QTimer::timeout, &app, [] {
      auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
      if (!box || box->objectName() != QLatin1String("resumeDialog")) return;
      if (auto* button = box->findChild<QPushButton*>(QStringLiteral("resumeButton"))) button->click();
    });
    answer.start(50);
    QTimer::singleShot(0, &window, &sp::ui::MainWindow::offerInterruptedRuns);
  } else {
    sp::ui::SourceSpec spec;
    spec.scene = "groove-textured";
    spec.width = 32;
    spec.height = 32;
    spec.channels = 1;
    spec.seed = 5;
    panel->setSourceSpec(spec);
    panel->setValidationCaptures(8);
    panel->setPace(0.02);  // slow enough for the test to stop it part way (about 10 s)
    QTimer::singleShot(0, panel, &sp::ui::AcquisitionPanel::start);
  }
  const int rc = app.exec();
  return rc != 0 ? rc : code;
}
