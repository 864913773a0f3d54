// Acquisitions in the ray space of a calibration: the devices panel keeps the chosen
// calibration (and its settings), the acquisition panel runs on the hardware layer's virtual
// camera through it in the calibration's ray space, a calibration of other devices is refused
// with its sentence before anything is captured, and on the virtual lab the wizard's
// calibration of the mirror-array rig is what the lightfield-3x3 acquisition goes through.

#include <QPushButton>
#include <QSettings>
#include <QCheckBox>
#include <QSignalSpy>
#include <QStandardItemModel>
#include <memory>
#include <string>

#include "core/calib/calibration_file.h"
#include "core/calib/calibration_session.h"
#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/acquisition_panel.h"
#include "ui/calibration/calibration_wizard.h"
#include "ui/devices/devices_panel.h"
#include "ui/devices/rig_measurement.h"

using namespace sp;
using namespace sp::ui;

namespace {

constexpr int kRays = 32;

DeviceChoice VirtualRig(const QString& scene, const QString& calibration = {}) {
  DeviceChoice c;
  c.camera = QStringLiteral("virtual:") + scene;
  c.calibration = calibration;
  return c;
}

// Calibrates the hardware layer's virtual camera on `scene` as a plain coaxial rig and writes
// the calibration; returns its path.
QString Calibrate(const QString& scene) {
  std::shared_ptr<core::RawRig> rig = OpenRawRigFor(VirtualRig(scene), nullptr, nullptr);
  core::CalibrationOptions o;
  o.ray_width = o.ray_height = kRays;
  o.views_x = o.views_y = 1;
  core::CalibrationSession s(*rig, o);
  if (!s.RunAll()) return {};
  const std::string path = test::ScratchDir("ui_calibrated_rig") + "/" + scene.toStdString() + ".json";
  core::WriteCalibration(path, s.Build());
  return QString::fromStdString(path);
}

}  // namespace

class TestCalibratedRig : public QObject {
  Q_OBJECT

 private slots:
  void devicesPanelKeepsTheCalibration() {
    const QString ini = QString::fromStdString(test::ScratchDir("ui_calibrated_rig")) + "/devices.ini";
    QFile::remove(ini);
    {
      DevicesPanel panel;
      QSignalSpy changed(&panel, &DevicesPanel::choiceChanged);
      panel.setCameraId(QStringLiteral("virtual:subsurface"));
      panel.setCalibration(QStringLiteral("/data/rig.json"));
      QCOMPARE(changed.count(), 2);
      QCOMPARE(changed.last().at(0).value<DeviceChoice>().calibration, QStringLiteral("/data/rig.json"));
      QCOMPARE(panel.model()->findItems(QStringLiteral("rig.json"), Qt::MatchRecursive).size(), 1);
      QSettings s(ini, QSettings::IniFormat);
      panel.saveSettings(s);
    }
    DevicesPanel panel;
    QSettings s(ini, QSettings::IniFormat);
    panel.loadSettings(s);
    QCOMPARE(panel.calibration(), QStringLiteral("/data/rig.json"));
    // "Uncalibrated" clears it.
    for (QPushButton* b : panel.findChildren<QPushButton*>())
      if (b->text() == QStringLiteral("Uncalibrated")) b->click();
    QVERIFY(panel.calibration().isEmpty());
  }

  // The GUI's fallback for an uncalibrated camera whose noise is not measured: the noise from
  // 4 repeats of every capture, chosen in the devices panel, kept in the settings, and said in
  // the rig's label; not offered with a calibration (its noise step measured the noise).
  void noiseFromRepeatsInTheDevicesPanel() {
    const QString ini = QString::fromStdString(test::ScratchDir("ui_calibrated_rig")) + "/repeats.ini";
    QFile::remove(ini);
    DeviceChoice chosen;
    {
      DevicesPanel panel;
      QSignalSpy changed(&panel, &DevicesPanel::choiceChanged);
      panel.setCameraId(QStringLiteral("virtual:plane"));
      QCheckBox* repeats = nullptr;
      for (QCheckBox* b : panel.findChildren<QCheckBox*>())
        if (b->text().contains(QStringLiteral("noise on every capture"))) repeats = b;
      QVERIFY(repeats && repeats->isEnabled());
      repeats->setChecked(true);
      chosen = changed.last().at(0).value<DeviceChoice>();
      QCOMPARE(chosen.noise_repeats, 4);
      QSettings s(ini, QSettings::IniFormat);
      panel.saveSettings(s);
      panel.setCalibration(QStringLiteral("/data/rig.json"));
      QVERIFY(!repeats->isEnabled());
    }
    DevicesPanel panel;
    QSettings s(ini, QSettings::IniFormat);
    panel.loadSettings(s);
    std::string label;
    const std::unique_ptr<core::Measurement> m = OpenRigMeasurement(chosen, 8, 8, &label);
    qInfo("%s", label.c_str());
    QVERIFY(m);
    QVERIFY2(label.find("camera noise: measured on every capture (4 repeats") != std::string::npos, label.c_str());
    for (QCheckBox* b : panel.findChildren<QCheckBox*>())
      if (b->text().contains(QStringLiteral("noise on every capture"))) QVERIFY(b->isChecked());
  }

  void acquiresInTheCalibrationsRaySpace() {
    const QString calibration = Calibrate(QStringLiteral("subsurface"));
    QVERIFY(!calibration.isEmpty());
    AcquisitionPanel panel;
    SourceSpec spec;
    spec.width = spec.height = 16;  // the form's size: not the calibration's, which wins
    panel.setSourceSpec(spec);
    panel.setPace(0);
    panel.setDevices(VirtualRig(QStringLiteral("subsurface"), calibration));
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    panel.startAnyway();  // without the set-up checklist (its own test)
    QVERIFY2(panel.running(), "the run on the calibrated rig did not start");
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 60000);
    const auto o = finished.last().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY2(o->error.empty(), o->error.c_str());
    QVERIFY(o->run.result.complete);
    QVERIFY(o->run.result.tensor);
    QCOMPARE(o->run.result.tensor->width(), kRays);
    QVERIFY(o->run.result.patterns > 0);

    // The same calibration with another scene in front of the virtual camera: the same
    // device, so it runs (cancelled here).
    panel.setDevices(VirtualRig(QStringLiteral("plane"), calibration));
    panel.startAnyway();
    QVERIFY2(panel.running(), "the calibration was refused for the same camera before another scene");
    panel.cancel();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 2, 60000);
  }

  void virtualLabLightFieldThroughTheWizardsCalibration() {
    // The wizard on the virtual lab writes a calibration of its mirror-array rig...
    const QString path =
        QString::fromStdString(test::ScratchDir("ui_calibrated_rig") + "/mirror-array.json");
    {
      std::unique_ptr<CalibrationWizard> w(CalibrationWizard::ForVirtualLab(36));
      for (int k = 0; k < core::kCalibrationSteps; ++k) w->runStepHere(core::CalibrationStep(k));
      QVERIFY(w->session().AllPassed());
      w->writeCalibration(path);
    }
    // ... which the lightfield-3x3 acquisition on the virtual lab then goes through, at the
    // calibration's size (not the form's).
    AcquisitionPanel panel;
    SourceSpec spec;
    spec.scene = "lightfield-3x3";
    spec.width = spec.height = 24;
    spec.channels = 3;
    panel.setSourceSpec(spec);
    panel.setPace(0);
    DeviceChoice lab;
    lab.calibration = path;
    panel.setDevices(lab);
    QCOMPARE(panel.sourceSpec().calibration, path.toStdString());
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    panel.start();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 120000);
    QVERIFY(panel.source() && panel.source()->calibrated());
    QCOMPARE(panel.source()->width(), 36);
    QVERIFY(QString::fromStdString(panel.source()->description()).contains("mirror-array.json"));
    const auto o = finished.last().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY2(o->error.empty(), o->error.c_str());
    QVERIFY(o->run.result.complete);
    QCOMPARE(o->run.result.tensor->width(), 36);
    // Against what the calibrated rig reads without noise: broad light (block mosaics, smooth
    // light) within 3% (1.6% at this size on the command line); the headline is the worst class
    // (here point light, single rays through the mirror array).
    const sp::core::ErrorByClass& e = o->run.result.error;
    qInfo("%lld patterns, relit error %.4f (worst class), broad light %.4f",
          static_cast<long long>(o->run.result.patterns), o->run.result.relit_error, e.broad);
    QVERIFY(e.valid());
    QCOMPARE(o->run.result.relit_error, e.headline);
    QVERIFY(e.headline >= e.broad && e.headline >= e.of(sp::core::LightClass::kPoint).rms);
    QVERIFY(e.broad >= 0);
    QVERIFY2(e.broad <= 0.03, qPrintable(QString::number(e.broad)));

    // Another scene on the virtual lab does not use it, and says so.
    spec.scene = "groove-textured";
    panel.setSourceSpec(spec);
    QVERIFY(panel.sourceSpec().calibration.empty());
  }
};

SP_UI_TEST_MAIN(TestCalibratedRig)
#include "test_calibrated_rig.moc"
