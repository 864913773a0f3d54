// The calibration wizard on the virtual lab's mirror-array rig: every page runs its step on the
// worker thread and shows pass and its figures, a corrected outline makes the ray space step
// run again, the last page writes a calibration that reads back and fits the rig, and the
// screenshot function writes one non-blank PNG per page.

#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableWidget>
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
