// The calibration wizard on the virtual lab's mirror-array rig: every page runs its step on the
// worker thread and shows pass and its figures, a corrected outline makes the ray space step
// run again, the last page writes a calibration that reads back and fits the rig, and the
// screenshot function writes one non-blank PNG per page. On the chosen devices (the hardware
// layer's virtual camera) it runs the same steps, prompting for the projector's lamp.

#include <QComboBox>
#include <QDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTableWidget>
#include <QTimer>
#include <filesystem>

#include "core/calib/calibration_file.h"
#include "tests/ui/ui_test_main.h"
#include "ui/calibration/calibration_wizard.h"
#include "ui/image/image_view.h"

using namespace sp::ui;
using sp::core::CalibrationStep;

namespace {

constexpr int kRays = 36;

// True when the image has at least two distinct colours.
bool NotBlank(const QImage& image) {
  if (image.isNull()) return false;
  const QRgb first = image.pixel(0, 0);
  for (int y = 0; y < image.height(); y += 3)
    for (int x = 0; x < image.width(); x += 3)
      if (image.pixel(x, y) != first) return true;
  return false;
}

}  // namespace

class TestCalibrationWizard : public QObject {
  Q_OBJECT

 private slots:
  void runsFromStartToFinish() {
    std::unique_ptr<CalibrationWizard> w(CalibrationWizard::ForVirtualLab(kRays));
    w->show();
    QSignalSpy finished(w.get(), &CalibrationWizard::stepFinished);
    for (int k = 0; k < sp::core::kCalibrationSteps; ++k) {
      CalibrationStepPage* page = w->stepPage(CalibrationStep(k));
      QCOMPARE(w->currentPage(), page);
      QVERIFY(!page->isComplete());
      QVERIFY(page->runButton()->isEnabled());
      page->runButton()->click();
      QVERIFY(w->busy());
      QVERIFY(finished.wait(120000));
      const QList<QVariant> args = finished.takeFirst();
      QCOMPARE(args.at(0).toInt(), k);
      QVERIFY2(args.at(1).toBool(), qPrintable(args.at(2).toString()));
      QVERIFY(page->isComplete());
      QVERIFY(page->verdict()->text().contains(QStringLiteral("PASS")));
      QVERIFY(NotBlank(page->preview()->image()));
      QCOMPARE(page->runButton()->text(), QStringLiteral("Redo"));
      if (CalibrationStep(k) == CalibrationStep::kSegmentation)
        QCOMPARE(page->outlines()->rowCount(), 9);
      w->next();
    }
    // The figures: 9 views, mapping within 0.5 px of the truth.
    QCOMPARE(int(w->session().segmentation()->views.size()), 9);
    QVERIFY(w->session().ray_space()->camera_error_px <= 0.5);

    // A user's correction of view 1's outline discards the ray space, which is redone.
    CalibrationStepPage* seg = w->stepPage(CalibrationStep::kSegmentation);
    const double x = seg->outlines()->item(0, 0)->text().toDouble();
    seg->outlines()->item(0, 0)->setText(QString::number(x + 0.05, 'f', 2));
    QVERIFY(w->session().segmentation()->views[0].adjusted);
    QVERIFY(!w->session().ray_space().has_value());
    QVERIFY(!w->stepPage(CalibrationStep::kRaySpace)->isComplete());
    w->runStep(CalibrationStep::kRaySpace);
    QVERIFY(finished.wait(60000));
    QVERIFY(finished.takeFirst().at(1).toBool());
    w->runStep(CalibrationStep::kSymmetry);
    QVERIFY(finished.wait(60000));
    QVERIFY(finished.takeFirst().at(1).toBool());

    // The last page writes the calibration; it reads back and fits the rig.
    QCOMPARE(w->currentPage(), static_cast<QWizardPage*>(w->savePage()));
    const std::string path = sp::test::ScratchDir("ui_calibration") + "/calib.json";
    w->savePage()->path()->setText(QString::fromStdString(path));
    QVERIFY(!w->savePage()->isComplete());
    w->savePage()->writeButton()->click();
    QVERIFY2(w->savePage()->isComplete(), qPrintable(w->savePage()->status()->text()));
    QVERIFY(std::filesystem::exists(path));
    const sp::core::Calibration c = sp::core::ReadCalibration(path);
    QCOMPARE(c.ray_width, kRays);
    QCOMPARE(int(c.views.size()), 9);
    QVERIFY(std::abs(c.response.gamma - 2.2) < 0.05);

    // A file that cannot be written says so.
    w->savePage()->path()->setText(QStringLiteral("/nonexistent-dir/calib.json"));
    w->savePage()->writeButton()->click();
    QVERIFY(!w->savePage()->isComplete());
    QVERIFY(w->savePage()->status()->text().contains(QStringLiteral("Not written")));
  }

  void runsOnTheChosenDevices() {
    // The hardware layer's virtual camera and its simulated projector, through the same path as
    // a GenICam camera and a projector screen: a plain coaxial rig of 32 x 32 rays.
    DeviceChoice choice;
    choice.camera = QStringLiteral("virtual:subsurface");
    sp::core::CalibrationOptions o;
    o.ray_width = o.ray_height = 32;
    o.views_x = o.views_y = 1;
    std::unique_ptr<CalibrationWizard> w(
        CalibrationWizard::ForDevices(choice, o, /*prompt_projector_off=*/true));
    QVERIFY(w->windowTitle().contains(QStringLiteral("virtual")));
    w->show();
    // The user answers every prompt to switch the projector.
    QTimer answer;
    connect(&answer, &QTimer::timeout, this, [] {
      if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) box->accept();
    });
    answer.start(20);
    QSignalSpy finished(w.get(), &CalibrationWizard::stepFinished);
    for (int k = 0; k < sp::core::kCalibrationSteps; ++k) {
      w->runStep(CalibrationStep(k));
      QVERIFY(finished.wait(120000));
      const QList<QVariant> args = finished.takeFirst();
      QVERIFY2(args.at(1).toBool(), qPrintable(args.at(2).toString()));
      if (k == 0) {
        // Off for the dark level, on, off for the dim image, on: its black level is measured.
        QCOMPARE(w->projectorPrompts(), 4);
        QVERIFY(w->session().exposure()->black_level_measured);
      }
    }
    QCOMPARE(int(w->session().segmentation()->views.size()), 1);
    const std::string path = sp::test::ScratchDir("ui_calibration_devices") + "/calib.json";
    w->writeCalibration(QString::fromStdString(path));
    const sp::core::Calibration c = sp::core::ReadCalibration(path);
    QCOMPARE(c.ray_width, 32);
    QVERIFY(c.rig.camera.find("virtual lab camera") != std::string::npos);
    QVERIFY(c.rig.camera.find("subsurface") == std::string::npos);  // the device, not its scene
    QVERIFY(std::abs(c.response.gamma - 1.0) < 0.05);  // the virtual projector is linear

    // The virtual lab's own camera is not a device: refused with a sentence.
    QVERIFY_THROWS_EXCEPTION(std::runtime_error, CalibrationWizard::ForDevices(DeviceChoice(), o, false));
  }

  void setUpDialogForDevices() {
    // The menu's entry on chosen devices: a dialog asks for the views and the ray space first.
    DeviceChoice choice;
    choice.camera = QStringLiteral("virtual:plane");
    QTimer fill;
    bool filled = false;
    connect(&fill, &QTimer::timeout, this, [&filled] {
      auto* dialog = qobject_cast<QDialog*>(QApplication::activeModalWidget());
      if (!dialog || filled) return;
      dialog->findChild<QComboBox*>()->setCurrentIndex(1);  // 1 x 1
      const QList<QSpinBox*> sizes = dialog->findChildren<QSpinBox*>();
      QCOMPARE(sizes.size(), 2);
      sizes[0]->setValue(32);
      sizes[1]->setValue(16);
      filled = true;
      dialog->accept();
    });
    fill.start(20);
    OpenCalibrationWizard(nullptr, choice);
    QVERIFY(filled);
    CalibrationWizard* opened = nullptr;
    for (QWidget* top : QApplication::topLevelWidgets())
      if (auto* w = qobject_cast<CalibrationWizard*>(top)) opened = w;
    QVERIFY(opened);
    QCOMPARE(opened->session().options().views_x, 1);
    QCOMPARE(opened->session().options().ray_width, 32);
    QCOMPARE(opened->session().options().ray_height, 16);
    QCOMPARE(opened->session().rig().identity().camera_width, 64);
    opened->close();  // deleted on close
  }

  void screenshotsOfEveryPage() {
    const QString dir = QString::fromStdString(sp::test::ScratchDir("ui_calibration_shots"));
    QString error;
    const QStringList files = WriteCalibrationScreenshots(dir, &error);
    QVERIFY2(error.isEmpty(), qPrintable(error));
    QCOMPARE(files.size(), sp::core::kCalibrationSteps + 1);
    for (const QString& f : files) {
      const QImage image(f);
      QVERIFY2(NotBlank(image), qPrintable(f));
      QVERIFY(image.width() >= 400);
    }
  }
};

SP_UI_TEST_MAIN(TestCalibrationWizard)
#include "test_calibration_wizard.moc"
