// The set-up checklist before a capture on devices, on the hardware layer's virtual camera: it
// passes at the rig's default exposure with the numbers of each item, fails its exposure item
// on a saturating exposure and says so, and gates the acquisition panel's Start (the checklist
// shown instead of a run; Start anyway; a passed checklist starts at once; a change of devices,
// size or exposure forgets the pass). Devices that are not there fail their items in words.

#include <QLabel>
#include <QPushButton>
#include <QSignalSpy>

#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/acquisition_panel.h"
#include "ui/acquisition/setup_checklist_dialog.h"

using namespace sp;
using namespace sp::ui;

namespace {

constexpr int kRays = 16;
constexpr double kBaseExposureUs = 10000;  // the rig's default (core::CameraModelOptions)

DeviceChoice VirtualCamera() {
  DeviceChoice c;
  c.camera = QStringLiteral("virtual");
  return c;
}

void SetUp(AcquisitionPanel& panel, const DeviceChoice& devices = VirtualCamera()) {
  SourceSpec s;
  s.scene = "groove-textured";
  s.width = kRays;
  s.height = kRays;
  s.channels = 1;
  panel.setSourceSpec(s);
  panel.setMethod(core::Method::kSymmetric);
  panel.setPace(0);
  panel.setDevices(devices);
}

// Runs the whole checklist (or one item) and waits for it.
bool RunAndWait(AcquisitionPanel& panel, int item = -1) {
  QSignalSpy finished(&panel, &AcquisitionPanel::checklistFinished);
  if (item < 0)
    panel.runChecklist();
  else
    panel.runChecklistItem(item);
  return finished.wait(30000) || finished.count() == 1;
}

QString Summary(const AcquisitionPanel& panel, CheckItem item) {
  return QString::fromStdString(panel.checklistResult().item(item).summary);
}

// Starts on the devices and ends the run at once.
void CancelRun(AcquisitionPanel& panel) {
  QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
  panel.cancel();
  QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 20000);
}

}  // namespace

class TestSetupChecklist : public QObject {
  Q_OBJECT

 private slots:
  void passesAtTheDefaultExposureWithItsNumbers() {
    AcquisitionPanel panel;
    SetUp(panel);
    QVERIFY(RunAndWait(panel));
    const ChecklistResult& r = panel.checklistResult();
    for (const CheckResult& c : r.items)
      qInfo("%-24s %s", CheckItemTitle(c.item), c.summary.c_str());
    QVERIFY2(r.passed(), r.FailedTitles().c_str());
    QVERIFY(panel.checklistPassed());

    // Exposure: white well inside the range, nothing saturated, black above the dark level.
    QCOMPARE(r.exposure.exposure_us, kBaseExposureUs);
    QVERIFY2(r.exposure.white_p99_fraction > 0.1 && r.exposure.white_p99_fraction < 0.95,
             qPrintable(Summary(panel, CheckItem::kExposure)));
    QVERIFY(r.exposure.saturated_share <= 1e-3);
    QCOMPARE(r.exposure.dark_level_dn, 64.0);
    QVERIFY2(r.exposure.black_median_dn > r.exposure.dark_level_dn - 3 * r.exposure.read_noise_dn,
             qPrintable(Summary(panel, CheckItem::kExposure)));
    QCOMPARE(r.exposure.black_zero_share, 0.0);
    QVERIFY(Summary(panel, CheckItem::kExposure).contains(QStringLiteral("exposure 10000 us")));
    // The simulated projector presents at once: the loopback does not apply.
    QVERIFY(!r.item(CheckItem::kSettle).applies);
    QVERIFY(r.item(CheckItem::kSettle).passed);
    // The virtual camera is coaxial with its projector.
    QVERIFY(r.alignment.found > 10);
    QVERIFY2(r.alignment.misalignment_px < 0.5, qPrintable(Summary(panel, CheckItem::kAlignment)));
    // Reciprocity on a few blocks of the 16 x 16 rays.
    QVERIFY(r.symmetry.blocks >= 3);
    QVERIFY(r.symmetry.pairs >= 3);
    QVERIFY2(r.symmetry.asymmetry < 0.05, qPrintable(Summary(panel, CheckItem::kSymmetry)));
    // Capture time: measured, times brute force's count as the bound of a symmetric run.
    QVERIFY(r.capture_time.timed >= 2);
    QVERIFY(r.capture_time.capture_s > 0);
    QVERIFY(r.capture_time.upper_bound);
    QCOMPARE(r.capture_time.patterns,
             int64_t(kRays * kRays + panel.runOptions().validation.captures));
    QVERIFY(
        Summary(panel, CheckItem::kCaptureTime).contains(QStringLiteral("known only as it runs")));
    QCOMPARE(panel.checklistDialog()->statusText(CheckItem::kExposure), QStringLiteral("Passed"));
    QCOMPARE(panel.checklistDialog()
                 ->findChild<QPushButton*>(QStringLiteral("checklistStartButton"))
                 ->text(),
             QStringLiteral("Start"));

    // A passed checklist: Start goes straight on.
    panel.start();
    QVERIFY2(panel.running(), "Start after a passed checklist did not start the run");
    CancelRun(panel);

    // Another exposure: the pass is for the exposure it checked.
    panel.setExposure(2 * kBaseExposureUs);
    QVERIFY(!panel.checklistPassed());
    QVERIFY(!panel.checklistResult().item(CheckItem::kExposure).ran);
    panel.start();
    QVERIFY(!panel.running());
    QVERIFY(panel.checklistDialog()->isVisible());
  }

  void aChangeOfDevicesOrSizeForgetsThePass() {
    AcquisitionPanel panel;
    SetUp(panel);
    QVERIFY(RunAndWait(panel));
    QVERIFY2(panel.checklistPassed(), panel.checklistResult().FailedTitles().c_str());
    SourceSpec s = panel.sourceSpec();
    s.width = s.height = 12;
    panel.setSourceSpec(s);
    QVERIFY(!panel.checklistPassed());

    s.width = s.height = kRays;
    panel.setSourceSpec(s);
    QVERIFY(RunAndWait(panel));
    QVERIFY(panel.checklistPassed());
    DeviceChoice other = VirtualCamera();
    other.noise_repeats = 2;
    panel.setDevices(other);
    QVERIFY(!panel.checklistPassed());
    QVERIFY(!panel.checklistResult().item(CheckItem::kSymmetry).ran);
  }

  void failsItsExposureItemOnASaturatingExposure() {
    AcquisitionPanel panel;
    SetUp(panel);
    panel.setExposure(50 * kBaseExposureUs);
    QVERIFY(RunAndWait(panel, int(CheckItem::kExposure)));
    const ChecklistResult& r = panel.checklistResult();
    const QString summary = Summary(panel, CheckItem::kExposure);
    qInfo("%s", qPrintable(summary));
    QVERIFY(r.item(CheckItem::kExposure).ran);
    QVERIFY(!r.item(CheckItem::kExposure).passed);
    QVERIFY2(summary.contains(QStringLiteral("saturates: shorten the exposure")),
             qPrintable(summary));
    QVERIFY(r.exposure.saturated_share > 0.05);
    QCOMPARE(QString::fromStdString(r.FailedTitles()), QStringLiteral("Exposure"));
    QCOMPARE(panel.checklistDialog()->statusText(CheckItem::kExposure), QStringLiteral("Failed"));
    // The other items were not run: the redo was of the one item.
    QVERIFY(!r.item(CheckItem::kSymmetry).ran);

    // Start shows the checklist and names the failed item; the run does not start.
    QSignalSpy said(&panel, &AcquisitionPanel::statusMessage);
    panel.start();
    QVERIFY(!panel.running());
    QVERIFY(panel.checklistDialog()->isVisible());
    QVERIFY(said.count() >= 1);
    const QString message = said.last().at(0).toString();
    QVERIFY2(message.contains(QStringLiteral("checklist failed (Exposure)")), qPrintable(message));
  }

  void startWithoutAChecklistShowsItAndStartAnywayStarts() {
    AcquisitionPanel panel;
    SetUp(panel);
    QSignalSpy started(&panel, &AcquisitionPanel::runStarted);
    QVERIFY(!panel.checklistDialog()->isVisible());
    panel.start();
    QVERIFY(!panel.running());
    QCOMPARE(started.count(), 0);
    QVERIFY(panel.checklistDialog()->isVisible());
    QCOMPARE(panel.checklistDialog()->statusText(CheckItem::kExposure),
             QStringLiteral("Not checked"));
    auto* anyway =
        panel.checklistDialog()->findChild<QPushButton*>(QStringLiteral("checklistStartButton"));
    QVERIFY(anyway);
    QCOMPARE(anyway->text(), QStringLiteral("Start anyway"));
    anyway->click();
    QVERIFY2(panel.running(), "Start anyway did not start the run");
    QVERIFY(!panel.checklistDialog()->isVisible());
    CancelRun(panel);
  }

  void devicesThatAreNotThereFailTheirItemsInWords() {
    AcquisitionPanel panel;
    DeviceChoice gone;
    gone.camera = QStringLiteral("no-such-camera");
    gone.screen = QStringLiteral("HDMI-9");
    SetUp(panel, gone);
    QVERIFY(RunAndWait(panel));
    const ChecklistResult& r = panel.checklistResult();
    QVERIFY(!r.passed());
    for (const CheckResult& c : r.items) {
      qInfo("%-24s %s", CheckItemTitle(c.item), c.summary.c_str());
      QVERIFY(c.ran);
      QVERIFY(!c.passed);
    }
    QVERIFY2(Summary(panel, CheckItem::kSettle).contains(QStringLiteral("HDMI-9")),
             qPrintable(Summary(panel, CheckItem::kSettle)));
    QVERIFY2(Summary(panel, CheckItem::kExposure).contains(QStringLiteral("no-such-camera")),
             qPrintable(Summary(panel, CheckItem::kExposure)));
    QVERIFY2(Summary(panel, CheckItem::kSymmetry).contains(QStringLiteral("no-such-camera")),
             qPrintable(Summary(panel, CheckItem::kSymmetry)));
  }
};

SP_UI_TEST_MAIN(TestSetupChecklist)
#include "test_setup_checklist.moc"
