// symphoto: the lab GUI. Runs on the virtual lab by default.
//
//   symphoto                          the GUI, last session restored
//   symphoto --screenshot DIR         drives every view and writes one PNG per view into DIR

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QFile>
#include <QSettings>
#include <QTimer>
#include <cstdio>
#include <memory>

#include "app/version.h"
#include "ui/main_window.h"
#include "ui/screenshot_tour.h"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setApplicationName(QStringLiteral("symphoto"));
  QApplication::setOrganizationName(QStringLiteral("symphoto"));
  QApplication::setApplicationVersion(QStringLiteral(SP_VERSION));

  QCommandLineParser cli;
  cli.setApplicationDescription(
      QStringLiteral("Symmetric photography: measure, inspect and relight light transport."));
  cli.addHelpOption();
  cli.addVersionOption();
  QCommandLineOption shots(
      QStringLiteral("screenshot"),
      QStringLiteral(
          "Run a short acquisition, open every view and write one PNG per view into <dir>."),
      QStringLiteral("dir"));
  QCommandLineOption no_lightfield(
      QStringLiteral("no-lightfield"),
      QStringLiteral("Screenshot mode: skip the 3x3 light field (faster)."));
  QCommandLineOption shot_camera(
      QStringLiteral("screenshot-camera"),
      QStringLiteral("Screenshot mode: the hardware camera the live preview and the set-up "
                     "checklist are shown on (default: virtual, the hardware layer's simulated "
                     "camera; none: skip them)."),
      QStringLiteral("id"));
  QCommandLineOption shot_screen(
      QStringLiteral("screenshot-projector"),
      QStringLiteral("Screenshot mode: that camera's projector screen, an index (default: "
                     "virtual, the simulated camera's own projector)."),
      QStringLiteral("screen"));
  QCommandLineOption settings_file(
      QStringLiteral("settings"),
      QStringLiteral("Keep window layout and session in this INI file instead of the user's."),
      QStringLiteral("file"));
  cli.addOption(shots);
  cli.addOption(no_lightfield);
  cli.addOption(shot_camera);
  cli.addOption(shot_screen);
  cli.addOption(settings_file);
  cli.process(app);

  std::unique_ptr<QSettings> settings;
  if (cli.isSet(settings_file)) {
    settings = std::make_unique<QSettings>(cli.value(settings_file), QSettings::IniFormat);
  } else if (cli.isSet(shots)) {
    // Screenshots start from defaults and leave the user's settings alone.
    const QString ini = QDir(cli.value(shots)).filePath(QStringLiteral(".screenshot-settings.ini"));
    QFile::remove(ini);
    settings = std::make_unique<QSettings>(ini, QSettings::IniFormat);
  } else {
    settings = std::make_unique<QSettings>();
  }

  sp::ui::MainWindow window(settings.get());
  if (!cli.isSet(shots)) {
    window.show();
    // An acquisition the last symphoto did not live to end is offered for resumption.
    QTimer::singleShot(0, &window, &sp::ui::MainWindow::offerInterruptedRuns);
    return app.exec();
  }

  const QString dir = cli.value(shots);
  if (!QDir().mkpath(dir)) {
    std::fprintf(stderr, "symphoto: cannot create the screenshot directory %s\n", qPrintable(dir));
    return 2;
  }
  window.resize(1680, 1050);
  window.show();
  sp::ui::TourOptions options;
  options.dir = dir;
  options.lightfield = !cli.isSet(no_lightfield);
  if (cli.isSet(shot_camera))
    options.device_camera =
        cli.value(shot_camera) == QLatin1String("none") ? "" : cli.value(shot_camera).toStdString();
  if (cli.isSet(shot_screen)) options.device_screen = cli.value(shot_screen).toStdString();
  sp::ui::ScreenshotTour tour(&window, options);
  QObject::connect(&tour, &sp::ui::ScreenshotTour::progress, &app, [](const QString& m) {
    std::printf("%s\n", qPrintable(m));
    std::fflush(stdout);
  });
  int code = 1;
  QObject::connect(&tour, &sp::ui::ScreenshotTour::finished, &app,
                   [&](bool ok, const QString& message) {
                     std::printf("%s: %s\n", ok ? "done" : "failed", qPrintable(message));
                     code = ok ? 0 : 1;
                     app.quit();
                   });
  QTimer::singleShot(0, &tour, &sp::ui::ScreenshotTour::start);
  app.exec();
  return code;
}
